"""The gantry simulator, send_via_points and the demo launch over real ROS 2.

Skipped where rclpy is not installed. The nodes run as subprocesses (as ``ros2 run``
would start them) and a probe node in this process watches their topics. DDS stays on
loopback, in a domain of this module's own: the probe's context is initialized with it
and every subprocess gets it in its environment.
"""

import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy")

DOMAIN = 100 + os.getpid() % 50
LOOPBACK = {
    "RMW_IMPLEMENTATION": "rmw_cyclonedds_cpp",
    "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
    "CYCLONEDDS_URI": "<CycloneDDS><Domain><General><Interfaces>"
                      "<NetworkInterface name=\"lo\"/></Interfaces></General></Domain></CycloneDDS>",
}
# read when the middleware starts, which is after this module is imported
os.environ.update(LOOPBACK)

from geometry_msgs.msg import AccelStamped  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint  # noqa: E402

TIMEOUT = 20.0
STEP_NS = 5_000_000         # the gantry's default 200 Hz
# a short rest-to-rest case (~1 s at the planner's default limits)
CASE = """\
name: short
joint_names: ['x', 'y', 'z']
positions: [[0.0, 0.0, 0.0], [0.02, 0.01, 0.0], [0.04, 0.0, 0.01]]
limits: {velocity: 0.225, acceleration: 2.4, jerk: 2.4}
"""
TARGET = [0.04, 0.0, 0.01]


def environment() -> dict:
    return {**os.environ, **LOOPBACK, "ROS_DOMAIN_ID": str(DOMAIN), "PYTHONUNBUFFERED": "1"}


def start(*command: str) -> subprocess.Popen:
    """A process in a session of its own, so SIGINT reaches it as Ctrl-C would."""
    return subprocess.Popen(list(command), env=environment(), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)


def module(name: str, *ros_arguments: str) -> subprocess.Popen:
    return start(sys.executable, "-m", f"traj5455_ros.nodes.{name}", "--ros-args",
                 *ros_arguments)


def interrupt(process: subprocess.Popen, group: bool = True) -> tuple[int, str]:
    """SIGINT (to its process group, as Ctrl-C; or to the process alone), then the exit
    status and everything it printed."""
    if process.poll() is None:
        if group:
            os.killpg(process.pid, signal.SIGINT)
        else:
            process.send_signal(signal.SIGINT)
    try:
        output, _ = process.communicate(timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        output, _ = process.communicate()
        pytest.fail(f"{process.args} ignored SIGINT:\n{output}")
    return process.returncode, output


def wait_for(condition, timeout=TIMEOUT) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.02)
    return False


class Probe:
    """Records joint_states and the end-effector acceleration; publishes commands."""

    def __init__(self, context: Context):
        self.node = rclpy.create_node("gantry_probe", context=context)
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
    context = Context()
    rclpy.init(context=context, domain_id=DOMAIN)
    probe = Probe(context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(probe.node)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    yield probe
    executor.shutdown()
    probe.node.destroy_node()
    rclpy.try_shutdown(context=context)
    spinner.join(timeout=TIMEOUT)


def test_gantry_follows_commands_by_name_and_ignores_unusable_ones(probe):
    gantry = module("gantry_node", "-p", "initial_positions:=[0.1, 0.2, 0.3]")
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
        code, output = interrupt(gantry)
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


def test_a_bad_parameter_is_one_line_and_exit_1():
    gantry = module("gantry_node", "-p", "masses:=[1.0, 2.0]")
    output, _ = gantry.communicate(timeout=TIMEOUT)
    assert gantry.returncode == 1
    assert output.strip().splitlines()[-1] == \
        "traj5455_gantry: masses: need one value for all joints or one per joint (3), got 2"


def test_send_via_points_drives_planner_and_gantry_to_the_last_via_point(probe, tmp_path):
    case = tmp_path / "short.yaml"
    case.write_text(CASE, encoding="utf-8")
    planner = module("planner_node", "-p", "worker:=thread")
    gantry = module("gantry_node")
    try:
        assert wait_for(lambda: probe.near([0.0, 0.0, 0.0], 0.0)), "no joint_states"
        sent = subprocess.run(
            [sys.executable, "-m", "traj5455_ros.nodes.send_via_points", str(case),
             "--timeout", str(TIMEOUT)], env=environment(), capture_output=True, text=True,
            timeout=2 * TIMEOUT)
        assert sent.returncode == 0, sent.stdout + sent.stderr
        lines = sent.stdout.splitlines()
        assert lines[0] == "sending short: 3 via points"
        assert lines[1].startswith("request 1: planned (method 5455")
        assert lines[-1] == "request 1: completed"
        assert wait_for(lambda: probe.near(TARGET, 1e-6)), probe.position()
    finally:
        results = [interrupt(process) for process in (planner, gantry)]
    for code, output in results:
        assert code == 0 and "Traceback" not in output, output


def test_send_via_points_without_a_planner_gives_up_after_the_timeout(tmp_path):
    case = tmp_path / "short.yaml"
    case.write_text(CASE, encoding="utf-8")
    sent = subprocess.run(
        [sys.executable, "-m", "traj5455_ros.nodes.send_via_points", str(case), "--planner",
         "nobody", "--timeout", "1.0"], env=environment(), capture_output=True, text=True,
        timeout=TIMEOUT)
    assert sent.returncode == 1
    assert sent.stderr.strip() == ("send_via_points: no planner at /nobody within --timeout "
                                   "(1 s): nobody reads its via_points or writes its outcome")


def test_send_via_points_refuses_a_case_it_cannot_send(tmp_path):
    case = tmp_path / "jerk.yaml"
    case.write_text(CASE + "end: {jerk: 0.1}\n", encoding="utf-8")
    sent = subprocess.run([sys.executable, "-m", "traj5455_ros.nodes.send_via_points",
                           str(case)], env=environment(), capture_output=True, text=True,
                          timeout=TIMEOUT)
    assert sent.returncode == 2 and sent.stdout == ""
    assert "end.jerk: a planner request carries velocities and accelerations only" in sent.stderr


def _installed() -> bool:
    """Is the package installed where ``ros2 launch`` finds it (a sourced workspace)?"""
    try:
        from ament_index_python.packages import PackageNotFoundError, \
            get_package_share_directory
    except ImportError:
        return False
    try:
        get_package_share_directory("traj5455_ros")
    except PackageNotFoundError:
        return False
    return True


@pytest.mark.skipif(not _installed(), reason="traj5455_ros is not installed in a sourced "
                    "ROS workspace (colcon build, then source install/setup.bash)")
def test_demo_launch_brings_the_loop_up_and_shuts_down_cleanly_on_sigint(probe, tmp_path):
    case = tmp_path / "short.yaml"
    case.write_text(CASE, encoding="utf-8")
    launch = start("ros2", "launch", "traj5455_ros", "gantry_demo.launch.py")
    try:
        assert wait_for(lambda: probe.near([0.0, 0.0, 0.0], 0.0)), "no joint_states"
        sent = subprocess.run(["ros2", "run", "traj5455_ros", "send_via_points", str(case),
                               "--timeout", str(TIMEOUT)], env=environment(),
                              capture_output=True, text=True, timeout=2 * TIMEOUT)
        assert sent.returncode == 0, sent.stdout + sent.stderr
        assert wait_for(lambda: probe.near(TARGET, 1e-6)), probe.position()
    finally:
        # to launch alone: without a terminal it runs non-interactive and passes SIGINT on
        # to the nodes itself (Ctrl-C in a terminal reaches them directly instead)
        code, output = interrupt(launch, group=False)
    assert code == 0, output
    assert "Traceback" not in output, output
    assert "process has died" not in output, output
    for name in ("planner-1", "gantry_sim-2"):
        assert f"[INFO] [{name}]: process has finished cleanly" in output, output
