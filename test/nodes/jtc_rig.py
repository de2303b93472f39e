"""ros2_control's joint_trajectory_controller (JTC) fed by the planner: the rig of
``test_joint_trajectory_controller.py``.

The set-up of issue 15: ``mock_components/GenericSystem`` with three prismatic joints
x, y, z (position command; position and velocity state; ``calculate_dynamics``, so that
the velocity state is the commanded position's rate), controller_manager at 200 Hz,
joint_state_broadcaster, and JTC with ``interpolate_from_desired_state``; the planner
(method 5555, the paper's limits, ``feedback_topic`` /joint_states) fed to JTC by plan
(``~/planned_trajectory``) or by stream (``~/joint_trajectory``); Cyclone DDS on loopback.
ros2_control_node and the spawner run as subprocesses; the robot description is
published from the test (transient local), as robot_state_publisher would.

The executed motion is the mock's /joint_states: its accelerations are the finite
differences of its velocities over the message stamps. Import after
``pytest.importorskip`` of rclpy and control_msgs.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from ament_index_python.packages import PackageNotFoundError, get_package_prefix
from control_msgs.msg import JointTrajectoryControllerState
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.qos import DurabilityPolicy, QoSProfile
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory

from node_processes import NodeProcesses
from ros_environment import Session, wait_for
from traj5455_ros.nodes.conversions import duration_seconds
from traj5455_ros.nodes.conversions import outcome_fields, request_message
from traj5455_ros.cases.case_file import load_case_file
from traj5455_ros.cases.case_request import case_request

JOINTS = ("x", "y", "z")
UPDATE_RATE = 200.0                 # Hz, controller_manager
MAX_VELOCITY, MAX_ACCELERATION, MAX_JERK = 0.225, 2.4, 2.4     # the paper's limits
CONTROLLER = "joint_trajectory_controller"
CONTROLLER_TOPIC = f"/{CONTROLLER}/joint_trajectory"
PICK_AND_PLACE = Path(__file__).resolve().parents[2] / "config" / "pick_and_place.yaml"
PLAN, STREAM = "plan", "stream"


def ros2_control_prefix() -> str | None:
    """The install prefix of controller_manager when ros2_control with JTC and the
    broadcaster is installed, else None."""
    try:
        prefixes = {package: get_package_prefix(package) for package in
                    ("controller_manager", "joint_trajectory_controller",
                     "joint_state_broadcaster", "hardware_interface")}
    except (LookupError, ValueError, OSError):    # OSError: no ament index is set (pip)
        return None
    node = Path(prefixes["controller_manager"]) / "lib" / "controller_manager" / \
        "ros2_control_node"
    return prefixes["controller_manager"] if node.exists() else None


def robot_description(joints=JOINTS) -> str:
    """A URDF of prismatic joints in a chain, each with its ros2_control interfaces.

    The URDF limits are far above the planner's: JTC and the resource manager must not
    clip what is measured here.
    """
    axes = ("1 0 0", "0 1 0", "0 0 1")
    links = "".join(f'<link name="link_{name}"/>' for name in joints)
    chain = ["base"] + [f"link_{name}" for name in joints]
    urdf_joints = "".join(
        f'<joint name="{name}" type="prismatic"><parent link="{parent}"/>'
        f'<child link="{child}"/><axis xyz="{axes[index % 3]}"/>'
        f'<limit lower="-100" upper="100" velocity="100" effort="1000"/></joint>'
        for index, (name, parent, child) in enumerate(zip(joints, chain, chain[1:])))
    control = "".join(
        f'<joint name="{name}"><command_interface name="position"/>'
        f'<state_interface name="position"><param name="initial_value">0.0</param>'
        f'</state_interface><state_interface name="velocity"/></joint>' for name in joints)
    return (f'<?xml version="1.0"?><robot name="gantry"><link name="base"/>{links}'
            f'{urdf_joints}<ros2_control name="gantry" type="system"><hardware>'
            f'<plugin>mock_components/GenericSystem</plugin>'
            f'<param name="calculate_dynamics">true</param></hardware>{control}'
            f'</ros2_control></robot>')


def controllers_yaml(allow_nonzero_velocity_at_trajectory_end: bool,
                     joints=JOINTS) -> str:
    """controller_manager's and the controllers' parameters. Joint names are quoted: an
    unquoted y is a YAML 1.1 boolean, and ros2_control_node dies on it at start-up."""
    names = "[" + ", ".join(f'"{name}"' for name in joints) + "]"
    allow = "true" if allow_nonzero_velocity_at_trajectory_end else "false"
    return f"""\
controller_manager:
  ros__parameters:
    update_rate: {UPDATE_RATE:g}
    joint_state_broadcaster:
      type: joint_state_broadcaster/JointStateBroadcaster
    {CONTROLLER}:
      type: joint_trajectory_controller/JointTrajectoryController
{CONTROLLER}:
  ros__parameters:
    joints: {names}
    command_interfaces: ["position"]
    state_interfaces: ["position", "velocity"]
    interpolate_from_desired_state: true
    allow_nonzero_velocity_at_trajectory_end: {allow}
"""


@dataclass
class Recording:
    """What the rig saw, as received (lists appended from executor threads)."""

    joint_states: list = field(default_factory=list)     # (stamp, position, velocity)
    references: list = field(default_factory=list)       # (stamp, position, velocity)
    commands: list = field(default_factory=list)         # JointTrajectory to JTC
    outcomes: list = field(default_factory=list)         # (word, values)

    def words(self, request_id: int) -> list[str]:
        return [word for word, values in list(self.outcomes)
                if values.get("request_id") == str(request_id)]


def _stamp(header) -> float:
    return header.stamp.sec + header.stamp.nanosec * 1e-9


def _in_order(values: dict[str, int], names) -> list[int]:
    return [values[name] for name in names]


class Rig:
    """ros2_control_node + spawned controllers + the planner, in ``domain``.

    ``mode`` PLAN remaps ``~/planned_trajectory`` onto JTC's topic, STREAM
    ``~/joint_trajectory``; ``window_size`` is the planner's. JTC's ~/controller_state
    (200 Hz of large messages) is recorded only with ``record_references``: taking it
    kept a core of this 2-core machine busy in this process, and controller_manager's
    loop then ran irregular cycles (half of them more than 2 % off its period).
    """

    def __init__(self, tmp_path: Path, domain: int, mode: str, window_size: int = 2,
                 allow_nonzero_velocity_at_trajectory_end: bool = True,
                 record_references: bool = False):
        self.prefix = ros2_control_prefix()
        self.processes = NodeProcesses(domain)
        self.session = Session(domain)
        self.recording = Recording()
        parameters = tmp_path / "controllers.yaml"
        parameters.write_text(controllers_yaml(allow_nonzero_velocity_at_trajectory_end))
        node = self.session.node("jtc_rig")
        self.node = node
        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self._description = node.create_publisher(String, "/robot_description", latched)
        self._description.publish(String(data=robot_description()))
        node.create_subscription(JointState, "/joint_states", self._on_joint_state, 1000)
        if record_references:
            node.create_subscription(JointTrajectoryControllerState,
                                     f"/{CONTROLLER}/controller_state", self._on_reference,
                                     1000)
        node.create_subscription(JointTrajectory, CONTROLLER_TOPIC,
                                 self.recording.commands.append, 1000)
        node.create_subscription(DiagnosticStatus, "/traj5455_planner/outcome",
                                 self._on_outcome, 100)
        self._requests = node.create_publisher(JointTrajectory,
                                               "/traj5455_planner/via_points", 10)
        lib = Path(self.prefix) / "lib" / "controller_manager"
        self.control = self.processes.start(str(lib / "ros2_control_node"), "--ros-args",
                                            "--params-file", str(parameters))
        self.spawner = self.processes.start(
            str(lib / "spawner"), "joint_state_broadcaster", CONTROLLER,
            "--controller-manager", "/controller_manager", "--param-file", str(parameters),
            "--controller-manager-timeout", "60")
        source = "~/planned_trajectory" if mode == PLAN else "~/joint_trajectory"
        self.planner = self.processes.module(
            "planner_node", "-p", "joint_names:=['x','y','z']", "-p", "method:='5555'",
            "-p", f"max_velocity:=[{MAX_VELOCITY}]", "-p", f"max_acceleration:=[{MAX_ACCELERATION}]",
            "-p", f"max_jerk:=[{MAX_JERK}]", "-p", "feedback_topic:=/joint_states",
            "-p", f"window_size:={window_size}", "-r", f"{source}:={CONTROLLER_TOPIC}")

    def _on_joint_state(self, message: JointState) -> None:
        index = {name: i for i, name in enumerate(message.name)}
        order = _in_order(index, JOINTS)
        self.recording.joint_states.append(
            (_stamp(message.header), np.asarray(message.position)[order],
             np.asarray(message.velocity)[order]))

    def _on_reference(self, message: JointTrajectoryControllerState) -> None:
        index = {name: i for i, name in enumerate(message.joint_names)}
        order = _in_order(index, JOINTS)
        self.recording.references.append(
            (_stamp(message.header), np.asarray(message.reference.positions)[order],
             np.asarray(message.reference.velocities)[order]))

    def _on_outcome(self, status: DiagnosticStatus) -> None:
        self.recording.outcomes.append(outcome_fields(status))

    def wait_until_ready(self, timeout: float = 90.0) -> None:
        """Controllers active, planner subscribed to /joint_states and matched."""
        code, output = self.spawner.finish(timeout)
        if code != 0:
            raise AssertionError(f"spawner failed ({code}):\n{output}\n"
                                 f"ros2_control_node:\n{self.control.output}")
        if not self.planner.wait_for_output("streaming at", timeout):
            raise AssertionError(f"planner did not start:\n{self.planner.output}")
        matched = wait_for(lambda: self._requests.get_subscription_count() > 0
                           and self.node.count_publishers("/traj5455_planner/outcome") > 0
                           and len(self.recording.joint_states) > 50, timeout)
        if not matched:
            raise AssertionError("planner or joint_states not seen")

    def wait_for_recording_to_catch_up(self, margin: float = 0.3,
                                       timeout: float = 30.0) -> bool:
        """Until /joint_states stamped ``margin`` s after now has been received: with Fast
        DDS this process took the mock's 200 Hz joint_states up to ~2 s late."""
        until = self.node.get_clock().now().nanoseconds * 1e-9 + margin
        return wait_for(lambda: self.recording.joint_states
                        and self.recording.joint_states[-1][0] >= until, timeout)

    def send(self, case_path: Path = PICK_AND_PLACE) -> None:
        self._requests.publish(request_message(case_request(load_case_file(str(case_path)))))

    def close(self) -> None:
        try:
            self.planner.interrupt()
            self.control.interrupt()
        finally:
            self.session.close()
            self.processes.close()


# ---- what the recording says ----------------------------------------------------------


def series(rows) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(T,) stamps, (T, J) positions, (T, J) velocities, in stamp order, duplicates
    dropped."""
    rows = sorted(rows, key=lambda row: row[0])
    times = np.array([row[0] for row in rows])
    keep = np.append(True, np.diff(times) > 0)
    return (times[keep], np.array([row[1] for row in rows])[keep],
            np.array([row[2] for row in rows])[keep])


def finite_difference_acceleration(times: np.ndarray, velocities: np.ndarray) -> np.ndarray:
    """(T-1, J) velocity differences over stamp differences."""
    return np.diff(velocities, axis=0) / np.diff(times)[:, None]


def per_cycle_steps(velocities: np.ndarray) -> np.ndarray:
    """(T-1,) the largest change of any joint's velocity from one sample to the next."""
    return np.max(np.abs(np.diff(velocities, axis=0)), axis=1)


def regular_cycles(times: np.ndarray, tolerance: float = 0.02) -> np.ndarray:
    """(T-1,) True for the velocity differences i -> i+1 for which the cycles i-2 to i+1
    (the intervals between samples) all lasted 1/UPDATE_RATE within ``tolerance``.
    mock_components reports as velocity the position step of the previous cycle divided by
    the *current* cycle's length, so after a late cycle (8 ms, then a 2 ms catch-up:
    controller_manager's loop on a busy 2-core machine) it reports up to 4x the commanded
    speed for one sample: the finite-difference accelerations there measure the loop's
    jitter, not the command. Even a 10 % longer cycle reads as ~4 m/s² at 0.225 m/s, so
    the tolerance is 2 % (0.1 ms): on the development machine (a 2-core VM, whose loop ran
    0.9-14 ms cycles even at SCHED_FIFO) 55-60 % of the differences qualify."""
    ok = np.abs(np.diff(times) * UPDATE_RATE - 1.0) <= tolerance
    padded = np.concatenate([[False, False], ok, [False]])
    return np.all([padded[shift:shift + len(ok)] for shift in range(4)], axis=0)


def moving(velocities: np.ndarray, threshold: float = 1e-4) -> np.ndarray:
    """(T,) samples where some joint moves faster than ``threshold``."""
    return np.max(np.abs(velocities), axis=1) > threshold


def holds(times: np.ndarray, positions: np.ndarray, velocities: np.ndarray,
          threshold: float = 1e-4) -> int:
    """Cycles in which the position stands still between moving neighbours: JTC ran out
    of points and held them."""
    speed = np.max(np.abs(velocities), axis=1)
    still = speed < threshold
    return int(np.sum(still[1:-1] & (speed[:-2] > 10 * threshold)
                      & (speed[2:] > 10 * threshold)))


def stamp_gaps(commands) -> np.ndarray:
    """(M-1,) the intervals between the stamps of consecutive messages to JTC."""
    stamps = np.array(sorted(_stamp(message.header) for message in commands))
    return np.diff(stamps)


def plan_positions(message: JointTrajectory, times: np.ndarray) -> np.ndarray:
    """(T, J) a plan message's positions at clock times, linear between its samples
    (joints in the message's order)."""
    start = _stamp(message.header)
    offsets = np.array([duration_seconds(point.time_from_start) for point in message.points])
    values = np.array([point.positions for point in message.points])
    return np.column_stack([np.interp(times - start, offsets, values[:, j])
                            for j in range(values.shape[1])])


def goal_position(case_path: Path = PICK_AND_PLACE) -> np.ndarray:
    return np.asarray(load_case_file(str(case_path)).positions[-1], dtype=float)


def summary(recording: Recording, start: float | None = None) -> dict[str, float]:
    """The table's numbers from a recording (from clock time ``start`` on)."""
    times, positions, velocities = series(recording.joint_states)
    if start is not None:
        keep = times >= start
        times, positions, velocities = times[keep], positions[keep], velocities[keep]
    acceleration = np.max(np.abs(finite_difference_acceleration(times, velocities)), axis=1)
    regular = regular_cycles(times)
    result = {
        "max_acceleration": float(np.max(acceleration[regular])),
        "max_acceleration_irregular_cycles": float(np.max(acceleration[~regular], initial=0.0)),
        "regular_cycles": f"{np.sum(regular)} of {len(regular)}",
        "max_velocity": float(np.max(np.abs(velocities))),
        "max_position_step": float(np.max(np.abs(np.diff(positions, axis=0)))),
        "holds": holds(times, positions, velocities),
        "goal_error": float(np.max(np.abs(positions[-1] - goal_position()))),
    }
    if recording.references:
        _, _, reference_velocity = series(recording.references)
        steps = per_cycle_steps(reference_velocity)
        result["reference_max_step"] = float(np.max(steps))
        result["reference_steps_over_0.05"] = int(np.sum(steps > 0.05))
        result["reference_cycles"] = int(len(steps))
        result["reference_max_velocity"] = float(np.max(np.abs(reference_velocity)))
    splices = [float(values["start_time"]) for word, values in list(recording.outcomes)
               if word == "planned" and values.get("request_id") != "1"]
    if splices:
        # the differences of the cycles from 50 ms before the splice to 100 ms after it
        near = (times[:-1] >= splices[0] - 0.05) & (times[:-1] <= splices[0] + 0.1)
        result["splice_max_acceleration"] = float(np.max(acceleration[near & regular],
                                                         initial=0.0))
        result["splice_regular_cycles"] = f"{np.sum(near & regular)} of {np.sum(near)}"
    if recording.commands:
        gaps = stamp_gaps(recording.commands)
        result["max_stamp_gap"] = float(np.max(gaps)) if len(gaps) else 0.0
    return result


def describe(result: dict[str, float]) -> str:
    return ", ".join(f"{key} {value:.4g}" if isinstance(value, float) else f"{key} {value}"
                     for key, value in result.items())

