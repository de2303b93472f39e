"""The gantry simulator, traj5455_send and the demo launch over real ROS 2.

Skipped where rclpy is not installed. The nodes run as subprocesses (as ``ros2 run``
would start them) and a probe node in this process watches their topics, all in a
domain of this module's own.
"""

import importlib.util
import subprocess
import sys

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy")

from geometry_msgs.msg import AccelStamped  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint  # noqa: E402

from node_processes import NodeProcesses  # noqa: E402
from ros_environment import (TIMEOUT, Session, domain_id,  # noqa: E402
                             package_environment, wait_for)

DOMAIN = domain_id(__name__)
STEP_NS = 5_000_000         # the gantry's default 200 Hz
# a short rest-to-rest case (~1 s at the planner's default limits)
CASE = """\
name: short
joint_names: ['x', 'y', 'z']
positions: [[0.0, 0.0, 0.0], [0.02, 0.01, 0.0], [0.04, 0.0, 0.01]]
limits: {velocity: 0.225, acceleration: 2.4, jerk: 2.4}
"""
TARGET = [0.04, 0.0, 0.01]


class Probe:
    """Records joint_states and the end-effector acceleration; publishes commands."""

    def __init__(self, session: Session):
        self.node = session.node("gantry_probe")
        self.states: list[JointState] = []
        self.accelerations: list[AccelStamped] = []
        self.node.create_subscription(JointState, "/joint_states", self.states.append, 100)
        self.node.create_subscription(AccelStamped, "/traj5455_gantry/end_effector_acceleration",
                                      self.accelerations.append, 100)
        self.commands = self.node.create_publisher(
            JointTrajectory, "/traj5455_planner/joint_trajectory", 10)

    def command(self, names, positions) -> None:
        self.commands.publish(JointTrajectory(joint_names=list(names), points=[
            JointTrajectoryPoint(positions=[float(p) for p in positions])]))

    def position(self, names=("x", "y", "z")) -> np.ndarray | None:
        if not self.states:
            return None
        state = self.states[-1]
        return np.array([state.position[list(state.name).index(name)] for name in names])

    def near(self, target, tolerance) -> bool:
        position = self.position()
        return position is not None and bool(np.all(np.abs(position - target) <= tolerance))


@pytest.fixture
def probe():
    session = Session(DOMAIN)
    yield Probe(session)
    session.close()


@pytest.fixture
def processes():
    started = NodeProcesses(DOMAIN)
    yield started
    started.close()


def send_via_points(*arguments: str, timeout: float = 2 * TIMEOUT):
    """Run traj5455_send to its end (stdout and stderr apart); killed on a timeout."""
    return subprocess.run([sys.executable, "-m", "traj5455_ros.nodes.send_via_points",
                           *arguments], env=package_environment(DOMAIN), capture_output=True,
                          text=True, timeout=timeout)


def test_gantry_follows_commands_by_name_and_ignores_unusable_ones(probe, processes):
    gantry = processes.module("gantry_node", "-p", "initial_positions:=[0.1, 0.2, 0.3]")
    try:
        assert wait_for(lambda: probe.near([0.1, 0.2, 0.3], 0.0)), "no joint_states"
        assert wait_for(lambda: probe.commands.get_subscription_count() > 0)
        probe.command(["x", "y", "q"], [0.5, 0.5, 0.5])       # an unknown joint
        probe.command(["x", "y", "z"], [0.5, float("nan"), 0.5])
        probe.command(["x", "y"], [0.5, 0.5])                  # a joint missing
        count = len(probe.states)
        assert wait_for(lambda: len(probe.states) > count + 40)   # ~0.2 s of states
        assert probe.near([0.1, 0.2, 0.3], 0.0), "a refused command moved the gantry"
        probe.command(["z", "x", "y"], [0.25, 0.15, 0.2])     # any order
        assert wait_for(lambda: probe.near([0.15, 0.2, 0.25], 1e-6))
    finally:
        code, output = gantry.interrupt()
    assert code == 0 and "Traceback" not in output, output
    assert "ignoring a command: joint_names: unknown joint 'q'" in output
    states = list(probe.states)
    assert [list(s.name) for s in states[:1]] == [["x", "y", "z"]]
    # effort = mass (10 kg) * acceleration; stamps on the step grid, never repeated
    assert all(len(s.effort) == 3 and np.all(np.isfinite(s.effort)) for s in states)
    stamps = np.array([s.header.stamp.sec * 10**9 + s.header.stamp.nanosec for s in states])
    assert np.all(np.diff(stamps) > 0) and np.all(np.diff(stamps) % STEP_NS == 0)
    assert probe.accelerations and probe.accelerations[-1].header.frame_id == "base_link"
    assert any(abs(a.accel.linear.z) > 0 for a in probe.accelerations)   # the move to 0.25


def test_a_bad_parameter_is_one_line_and_exit_1(processes):
    code, output = processes.module("gantry_node", "-p", "masses:=[1.0, 2.0]").finish()
    assert code == 1
    assert output.strip().splitlines()[-1] == \
        "traj5455_gantry: masses: need one value for all joints or one per joint (3), got 2"


def test_send_via_points_drives_planner_and_gantry_to_the_last_via_point(probe, processes,
                                                                         tmp_path):
    case = tmp_path / "short.yaml"
    case.write_text(CASE, encoding="utf-8")
    planner = processes.module("planner_node", "-p", "worker:=thread")
    gantry = processes.module("gantry_node")
    try:
        assert wait_for(lambda: probe.near([0.0, 0.0, 0.0], 0.0)), "no joint_states"
        sent = send_via_points(str(case), "--timeout", str(TIMEOUT))
        assert sent.returncode == 0, sent.stdout + sent.stderr
        lines = sent.stdout.splitlines()
        assert lines[0] == "sending short: 3 via points"
        assert lines[1].startswith("request 1: planned (method 5455")
        assert lines[-1] == "request 1: completed"
        assert wait_for(lambda: probe.near(TARGET, 1e-6)), probe.position()
    finally:
        results = [process.interrupt() for process in (planner, gantry)]
    for code, output in results:
        assert code == 0 and "Traceback" not in output, output


def test_send_via_points_without_a_planner_gives_up_after_the_timeout(tmp_path):
    case = tmp_path / "short.yaml"
    case.write_text(CASE, encoding="utf-8")
    sent = send_via_points(str(case), "--planner", "nobody", "--timeout", "1.0")
    assert sent.returncode == 1
    assert sent.stderr.strip() == ("traj5455_send: no planner at /nobody within --timeout "
                                   "(1 s): nobody reads its via_points or writes its outcome")


def test_send_via_points_refuses_a_case_it_cannot_send(tmp_path):
    case = tmp_path / "jerk.yaml"
    case.write_text(CASE + "end: {jerk: 0.1}\n", encoding="utf-8")
    sent = send_via_points(str(case))
    assert sent.returncode == 2 and sent.stdout == ""
    assert "end.jerk: a planner request carries velocities and accelerations only" in sent.stderr


def _launchable() -> bool:
    """Can ``ros2 launch`` start this package: ros2launch installed, and traj5455_ros in the
    ament index it searches (a sourced colcon workspace)?"""
    if importlib.util.find_spec("ros2launch") is None:
        return False
    from ament_index_python.packages import get_package_share_directory
    try:
        get_package_share_directory("traj5455_ros")
    except (LookupError, OSError):      # not indexed, or no index set (AMENT_PREFIX_PATH)
        return False
    return True


@pytest.mark.launch
@pytest.mark.skipif(not _launchable(), reason="needs ros2launch and traj5455_ros installed "
                    "in a sourced ROS workspace (colcon build, then source install/setup.bash)")
def test_demo_launch_brings_the_loop_up_and_shuts_down_cleanly_on_sigint(probe, processes,
                                                                         tmp_path):
    case = tmp_path / "short.yaml"
    case.write_text(CASE, encoding="utf-8")
    launch = processes.start("ros2", "launch", "traj5455_ros", "gantry_demo.launch.py")
    try:
        assert wait_for(lambda: probe.near([0.0, 0.0, 0.0], 0.0)), \
            f"no joint_states:\n{launch.output}"
        code, output = processes.run("ros2", "run", "traj5455_ros", "traj5455_send",
                                     str(case), "--timeout", str(TIMEOUT))
        assert code == 0, output
        assert wait_for(lambda: probe.near(TARGET, 1e-6)), probe.position()
    finally:
        # to launch alone: without a terminal it runs non-interactive and passes SIGINT on
        # to the nodes itself (Ctrl-C in a terminal reaches them directly instead)
        code, output = launch.interrupt(group=False)
    assert code == 0, output
    assert "Traceback" not in output, output
    assert "process has died" not in output, output
    for name in ("traj5455_planner-1", "traj5455_gantry-2"):
        assert f"[INFO] [{name}]: process has finished cleanly" in output, output
