"""~/follow_joint_trajectory over real ROS 2, the way MoveIt uses it, with the simulated
gantry in the loop (skipped where rclpy or control_msgs is not installed).

Planner and an ActionClient run in this process, in a session of this module's own
(planning in the planner's worker process); the gantry runs as a subprocess, as
``ros2 run`` starts it, so a busy test process cannot starve its steps. The gantry's y
axis has a low servo bandwidth, so it lags the plan: enough for a path tolerance to catch
it, well inside max_tracking_error.
"""

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy")
pytest.importorskip("control_msgs.action")

from action_msgs.msg import GoalStatus  # noqa: E402
from builtin_interfaces.msg import Duration  # noqa: E402
from control_msgs.action import FollowJointTrajectory  # noqa: E402
from control_msgs.msg import JointTolerance  # noqa: E402
from diagnostic_msgs.msg import DiagnosticStatus  # noqa: E402
from rclpy.action import ActionClient  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint  # noqa: E402

from node_processes import NodeProcesses  # noqa: E402
from ros_environment import TIMEOUT, Session, domain_id, wait_for  # noqa: E402
from traj5455_ros.nodes.planner_node import PlannerNode  # noqa: E402
from traj5455_ros.runtime.follow_goal import ErrorCode  # noqa: E402

DOMAIN = domain_id(__name__)
ACTION = "/traj5455_planner/follow_joint_trajectory"
GOAL_ORDER = ["z", "x", "y"]
LAGGING_BANDWIDTH = 10.0        # rad/s on y (the others keep the default)


class Client:
    """An ActionClient, the outcome stream and the gantry's joint states."""

    def __init__(self, session):
        self.node = session.node("follow_client")
        self.action = ActionClient(self.node, FollowJointTrajectory, ACTION)
        self.feedback, self.outcomes, self.states = [], [], []
        self.node.create_subscription(DiagnosticStatus, "/traj5455_planner/outcome",
                                      self.outcomes.append, 100)
        self.node.create_subscription(JointState, "/joint_states", self.states.append, 10)

    def send(self, goal):
        future = self.action.send_goal_async(goal, feedback_callback=self.feedback.append)
        assert wait_for(future.done)
        handle = future.result()
        assert handle.accepted
        return handle

    def result(self, handle, timeout=3 * TIMEOUT):
        future = handle.get_result_async()
        assert wait_for(future.done, timeout)
        return future.result()

    def words(self):
        """The outcome stream as (outcome, {key: value}) pairs."""
        return [(status.message, {kv.key: kv.value for kv in status.values})
                for status in self.outcomes]

    def position(self, names=("x", "y", "z")):
        state = self.states[-1]
        return np.array([state.position[list(state.name).index(name)] for name in names])


def goal(positions, seconds_per_point=0.1, joint_names=GOAL_ORDER, **fields):
    """A time-parameterized goal as MoveIt sends it: increasing times, velocities set."""
    points = []
    for index, row in enumerate(positions):
        time = index * seconds_per_point
        points.append(JointTrajectoryPoint(
            positions=[float(v) for v in row], velocities=[0.0] * len(row),
            time_from_start=Duration(sec=int(time), nanosec=round(time % 1 * 1e9))))
    return FollowJointTrajectory.Goal(
        trajectory=JointTrajectory(joint_names=list(joint_names), points=points), **fields)


def line(start, end, points=30):
    """``points`` samples from ``start`` to ``end`` (goal order)."""
    return np.linspace(start, end, points)


@pytest.fixture(scope="module")
def ros():
    processes = NodeProcesses(DOMAIN)
    gantry = processes.module("gantry_node", "-p",
                              f"servo_bandwidth:=[50.0, {LAGGING_BANDWIDTH}, 50.0]")
    session = Session(DOMAIN, threads=6)
    # the process worker (the default): planning in a thread holds the GIL and delays the
    # stream on a busy machine
    planner = session.add(PlannerNode(context=session.context))
    client = Client(session)
    try:
        assert client.action.wait_for_server(timeout_sec=TIMEOUT)
        assert wait_for(lambda: client.states), gantry.output
        yield planner, gantry, client
    finally:
        planner.close()
        session.close()
        code, output = gantry.interrupt()
        processes.close()
        assert code == 0 and "Traceback" not in output, output


def at_rest(client):
    """Wait until the gantry stops moving; its position (x, y, z)."""
    def still():
        before = client.position()
        return wait_for(lambda: False, 0.2) or np.allclose(client.position(), before,
                                                           atol=1e-6)
    assert wait_for(still, 2 * TIMEOUT)
    return client.position()


def test_a_moveit_like_goal_succeeds_with_feedback_and_the_gantry_arrives(ros):
    planner, _, client = ros
    start = at_rest(client)[[2, 0, 1]]
    target = start + [0.02, 0.06, 0.01]
    client.feedback.clear()
    handle = client.send(goal(line(start, target), goal_tolerance=[
        JointTolerance(name="x", position=0.002)],
        goal_time_tolerance=Duration(sec=3)))
    response = client.result(handle)
    assert response.status == GoalStatus.STATUS_SUCCEEDED, response.result.error_string
    assert response.result.error_code == FollowJointTrajectory.Result.SUCCESSFUL
    assert client.feedback, "no feedback"
    feedback = client.feedback[-1].feedback
    assert list(feedback.joint_names) == GOAL_ORDER
    assert len(feedback.desired.positions) == 3 and len(feedback.desired.accelerations) == 3
    assert len(feedback.actual.velocities) == 3     # the gantry measures velocities
    assert np.allclose(np.array(feedback.error.positions),
                       np.array(feedback.desired.positions) - feedback.actual.positions)
    assert np.allclose(at_rest(client), target[[1, 2, 0]], atol=2e-3)
    words = [status.message for status in client.outcomes]
    assert "planned" in words and "completed" in words


def test_a_cancel_stops_smoothly_and_the_result_follows_at_rest(ros):
    _, _, client = ros
    start = at_rest(client)[[2, 0, 1]]
    # ~4 s: a cancel's stop starts no earlier than the splice lead, which covers twice the
    # longest recent compute time (seconds, for a 30-point goal on a busy machine)
    handle = client.send(goal(line(start, start + [0.0, -0.9, 0.0])))
    assert wait_for(lambda: np.abs(client.position()[0] - start[1]) > 0.01)
    cancel = handle.cancel_goal_async()
    assert wait_for(cancel.done)
    response = client.result(handle)
    assert response.status == GoalStatus.STATUS_CANCELED
    stopped = at_rest(client)
    assert abs(stopped[0] - (start[1] - 0.9)) > 0.05          # stopped on the way


def test_a_new_goal_preempts_the_running_one(ros):
    _, _, client = ros
    start = at_rest(client)[[2, 0, 1]]
    # back and forth along x, ~12 s: longer than the splice lead, which covers twice the
    # longest recent compute time (seconds, for the 30-point goal on a busy machine)
    away = start + [0.0, 0.3, 0.0]
    first = client.send(goal([start, away, start, away, start, away, start], 1.0))
    assert wait_for(lambda: np.abs(client.position()[0] - start[1]) > 0.01)
    target = start + [0.01, 0.1, 0.05]
    second = client.send(goal(line(start, target, 5)))
    response = client.result(first)
    assert response.status == GoalStatus.STATUS_ABORTED, "\n".join(map(str, client.words()))
    assert response.result.error_code == FollowJointTrajectory.Result.INVALID_GOAL
    assert response.result.error_string.startswith("superseded")
    assert client.result(second).status == GoalStatus.STATUS_SUCCEEDED
    assert np.allclose(at_rest(client), target[[1, 2, 0]], atol=2e-3)


@pytest.mark.parametrize("make, code, words", [
    (lambda start: goal(line(start[:2], start[:2] + 0.01), joint_names=["z", "x"]),
     FollowJointTrajectory.Result.INVALID_JOINTS, "joint 'y' is missing"),
    (lambda start: goal(line(start, start + 0.01), joint_names=["z", "x", "q"]),
     FollowJointTrajectory.Result.INVALID_JOINTS, "unknown joint 'q'"),
    (lambda start: goal(line(start, start + 0.01), path_tolerance=[
        JointTolerance(name="w", position=0.1)]),
     FollowJointTrajectory.Result.INVALID_GOAL, "path_tolerance[0].name: unknown joint 'w'"),
    (lambda start: goal([start, start + [0.0, float("nan"), 0.0]]),
     FollowJointTrajectory.Result.INVALID_GOAL, "points[1].positions"),
])
def test_a_bad_goal_ends_with_its_code_naming_the_field(ros, make, code, words):
    _, _, client = ros
    response = client.result(client.send(make(at_rest(client)[[2, 0, 1]])))
    assert response.status == GoalStatus.STATUS_ABORTED
    assert response.result.error_code == code and words in response.result.error_string


def test_keep_timing_beyond_the_limits_is_invalid_goal_naming_joint_segment_quantity(ros):
    planner, _, client = ros
    assert planner.set_parameters([Parameter("goal_timing", value="keep")])[0].successful
    try:
        start = at_rest(client)[[2, 0, 1]]
        response = client.result(client.send(goal(line(start, start + [0.0, 0.2, 0.0], 5),
                                                  seconds_per_point=0.1)))
    finally:
        planner.set_parameters([Parameter("goal_timing", value="retime")])
    assert response.result.error_code == FollowJointTrajectory.Result.INVALID_GOAL
    words = response.result.error_string
    assert "joint 'x'" in words and "beyond max_" in words and "in segment" in words


def test_the_lagging_axis_violates_a_path_tolerance_and_stops_smoothly(ros):
    _, _, client = ros
    start = at_rest(client)[[2, 0, 1]]
    response = client.result(client.send(goal(
        line(start, start + [0.0, 0.0, 0.25]),
        path_tolerance=[JointTolerance(name="y", position=0.005)])))
    assert response.status == GoalStatus.STATUS_ABORTED
    assert response.result.error_code == FollowJointTrajectory.Result.PATH_TOLERANCE_VIOLATED
    assert response.result.error_string.startswith("path_tolerance: joint 'y' position error")
    stopped = at_rest(client)
    assert abs(stopped[1] - (start[2] + 0.25)) > 0.05          # stopped on the way


def test_the_runtime_codes_are_control_msgs_codes():
    for code in ErrorCode:
        assert getattr(FollowJointTrajectory.Result, code.name) == code.value
