"""The repetitive task over real ROS 2: ~/run_cycle, and send_via_points with a repetitive
case driving planner and gantry (subprocesses, as ``ros2 run`` starts them). Skipped
where rclpy is not installed."""

import subprocess
import sys

import pytest

rclpy = pytest.importorskip("rclpy")

from std_srvs.srv import Trigger  # noqa: E402

from node_processes import NodeProcesses  # noqa: E402
from ros_environment import TIMEOUT, Session, domain_id, package_environment, \
    wait_for  # noqa: E402

DOMAIN = domain_id(__name__)
TASK = """\
name: short_task
joint_names: ['z', 'x', 'y']
repetitions: 2
speed_up: [[0.0, 0.0, 0.0], [0.01, 0.02, 0.01]]
cycle: [[0.01, 0.02, 0.01], [0.03, 0.05, 0.02], [0.01, 0.02, 0.01]]
slow_down: [[0.01, 0.02, 0.01], [0.0, 0.0, 0.0]]
limits: {velocity: 0.225, acceleration: 2.4, jerk: 2.4}
"""


@pytest.fixture
def processes():
    started = NodeProcesses(DOMAIN)
    yield started
    started.close()


def test_send_via_points_runs_a_repetitive_case_cycle_by_cycle(processes, tmp_path):
    case = tmp_path / "task.yaml"
    case.write_text(TASK, encoding="utf-8")
    planner = processes.module("planner_node", "-p", "worker:=thread")
    gantry = processes.module("gantry_node")
    try:
        session = Session(DOMAIN)
        try:
            client = session.node("cycle_probe").create_client(
                Trigger, "/traj5455_planner/run_cycle")
            assert client.wait_for_service(timeout_sec=TIMEOUT)
            future = client.call_async(Trigger.Request())     # nothing set yet
            assert wait_for(future.done)
            response = future.result()
            assert not response.success and "cycle_speed_up: needs at least 2 via points" \
                in response.message
        finally:
            session.close()
        sent = subprocess.run(
            [sys.executable, "-m", "traj5455_ros.nodes.send_via_points", str(case),
             "--timeout", str(2 * TIMEOUT)], env=package_environment(DOMAIN),
            capture_output=True, text=True, timeout=4 * TIMEOUT)
        assert sent.returncode == 0, sent.stdout + sent.stderr
        lines = sent.stdout.splitlines()
        assert "running short_task: speed-up, 2 x the cycle, slow-down" in lines
        ours = [line for line in lines if line.startswith("request ")]
        assert ours[0].split(": ")[1].startswith("planned (")
        assert [line.split(": ", 1)[1].split(" (")[0] for line in ours[1:]] == \
            ["cycle 1", "cycle 2", "completed"]
    finally:
        results = [process.interrupt() for process in (planner, gantry)]
    for code, output in results:
        assert code == 0 and "Traceback" not in output, output
