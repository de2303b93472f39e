"""FollowJointTrajectory goals on the planner runtime, in simulated time, without ROS.

Feedback is the commanded position of the last stream message (ideal tracking) plus
what a test adds: a lagging joint, an offset at the end. Every goal must end in exactly
one result, and a result that follows a stop must come once the stream is at rest.
"""

import re

import numpy as np
import pytest

from test_planner import (JOINTS, PATH, Simulation, assert_each_request_ends_once,
                          assert_stream_within_limits, jerk_steps, messages_after)
from traj5455_ros.runtime.tolerances import GoalError
from traj5455_ros.runtime.follow_goal import (ErrorCode, FollowGoals, GoalData, GoalStatus,
                                              goal_request)
from traj5455_ros.runtime.outcome import Outcome
from traj5455_ros.runtime.request import PointData, RequestData
from traj5455_ros.runtime.tolerances import (JointToleranceData, default_tolerances,
                                             first_violation, resolve_tolerances)

GOAL_ORDER = ("z", "x", "y")


def moveit_like(path, seconds_per_segment=0.4, points=30, joint_names=GOAL_ORDER):
    """A time-parameterized trajectory as MoveIt sends it: ``points`` samples of the
    piecewise-linear path through ``path``, increasing times, velocities on every point."""
    path = np.asarray(path, dtype=float)
    where = np.linspace(0, len(path) - 1, points)
    positions = np.stack([np.interp(where, np.arange(len(path)), column) for column in path.T],
                         axis=1)
    order = [JOINTS.index(name) for name in joint_names]
    velocities = np.gradient(positions, axis=0) / seconds_per_segment
    velocities[0] = velocities[-1] = 0
    return RequestData(joint_names, tuple(
        PointData(tuple(row[order]), tuple(v[order]), (), index * seconds_per_segment)
        for index, (row, v) in enumerate(zip(positions, velocities))))


class GoalSimulation(Simulation):
    """The planner simulation with the action's goal layer and per-tick feedback."""

    def __init__(self, **values):
        super().__init__(**values)
        self.goals = FollowGoals(self.planner)
        self.results = {}           # request id -> (time, result)
        self.disturbance = lambda now, commanded: commanded

    def tick(self):
        self.step += 1
        if self.messages:
            commanded = np.array(self.messages[-1].positions[0])
            measured = self.disturbance(self.now, commanded)
            # as the node does: the same feedback to the planner and to the goals
            self.planner.feedback(JOINTS, measured, self.now)
            self.goals.feedback(JOINTS, measured, (), self.now)
        self.executor.run()
        self.messages += self.planner.tick(self.now)
        self.collect()

    def collect(self):
        events = self.planner.take_events()
        self.events += events
        self.plans += self.planner.take_plans()
        if hasattr(self, "goals"):
            self.goals.observe(events, self.now)
            for request_id, result in self.goals.results(self.now):
                assert request_id not in self.results, "a second result"
                self.results[request_id] = (self.now, result)

    def send(self, goal):
        request_id = self.goals.submit(goal, self.now)
        self.collect()
        return request_id

    def run_until_result(self, request_id, limit=60.0):
        for _ in range(int(limit / self.period)):
            if request_id in self.results:
                return self.results[request_id]
            self.tick()
        raise AssertionError("no result")


def test_a_time_parameterized_goal_is_retimed_and_succeeds_with_feedback_in_its_order():
    simulation = GoalSimulation(goal_position_tolerance=1e-6)
    request_id = simulation.send(GoalData(moveit_like(PATH)))
    simulation.run(1.0)
    feedback = simulation.goals.feedback_of(request_id, simulation.now)
    assert feedback.joint_names == GOAL_ORDER
    commanded = simulation.planner.commanded(simulation.now)[1]
    order = [JOINTS.index(name) for name in GOAL_ORDER]
    assert np.allclose(feedback.desired, commanded[:3, order])
    assert np.allclose(feedback.error[0], feedback.desired[0] - feedback.actual[0])
    assert np.all(np.isnan(feedback.actual[1]))     # the feedback carried no velocities
    _, result = simulation.run_until_result(request_id)
    assert result.status is GoalStatus.SUCCEEDED and result.error_code is ErrorCode.SUCCESSFUL
    planned = simulation.event(request_id, Outcome.PLANNED)
    # retimed: minimum time, not MoveIt's 29 x 0.4 s
    assert float(planned.values["total_time"]) < 29 * 0.4
    assert np.allclose(simulation.messages[-1].positions, PATH[-1], atol=1e-9)
    assert_each_request_ends_once(simulation)


@pytest.mark.parametrize("joint_names, words", [
    (("x", "y"), "joint 'z' is missing"),
    (("x", "y", "q"), "unknown joint 'q'"),
])
def test_a_goal_without_exactly_the_configured_joints_is_invalid_joints(joint_names, words):
    simulation = GoalSimulation()
    goal = GoalData(RequestData(joint_names, (PointData([0.1] * len(joint_names)),)))
    request_id = simulation.send(goal)
    _, result = simulation.results[request_id]
    assert result.error_code is ErrorCode.INVALID_JOINTS and result.status is GoalStatus.ABORTED
    assert result.error_string.startswith("joint_names") and words in result.error_string
    assert simulation.outcomes(request_id) == [Outcome.REJECTED]    # one outcome stream


def test_keep_timing_that_breaks_a_limit_is_invalid_goal_naming_joint_segment_quantity():
    simulation = GoalSimulation(goal_timing="keep")
    path = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.1], [0.3, 0.0, 0.1], [0.3, 0.0, 0.0]]
    times = [0.0, 1.0, 1.3, 2.3]        # 0.3 in 0.3 s along x: beyond 0.225 m/s
    goal = GoalData(RequestData(JOINTS, tuple(PointData(p, time_from_start=t)
                                              for p, t in zip(path, times))))
    request_id = simulation.send(goal)
    _, result = simulation.run_until_result(request_id)
    assert result.error_code is ErrorCode.INVALID_GOAL
    words = result.error_string
    # the worst ratio names its quantity (here the jerk of the rushed segment)
    assert re.search(r"joint 'x' to (velocity|acceleration|jerk) [\d.]+, beyond max_\1", words)
    assert "segment 1 (from time_from_start 1 s to 1.3 s)" in words, words


def test_keep_timing_within_the_limits_runs_with_the_given_durations():
    simulation = GoalSimulation(goal_timing="keep")
    times = np.arange(len(PATH)) * 1.5
    request_id = simulation.send(GoalData(RequestData(JOINTS, tuple(
        PointData(p, time_from_start=t) for p, t in zip(PATH, times)))))
    _, result = simulation.run_until_result(request_id)
    assert result.status is GoalStatus.SUCCEEDED
    planned = simulation.event(request_id, Outcome.PLANNED)
    assert float(planned.values["total_time"]) == pytest.approx(times[-1])


def test_keep_without_times_is_refused_in_words():
    with pytest.raises(GoalError, match="goal_timing is keep"):
        goal_request(RequestData(JOINTS, (PointData(PATH[0]), PointData(PATH[1]))), "keep")


def test_a_path_tolerance_violation_stops_smoothly_and_reports_after_the_stop():
    simulation = GoalSimulation(publish_rate=500.0)
    lag = 0.3       # s: y follows the command this late (a slow axis)
    history = []

    def lagging(now, commanded):
        history.append((now, commanded.copy()))
        late = [c for t, c in history if t <= now - lag]
        measured = commanded.copy()
        measured[1] = late[-1][1] if late else history[0][1][1]
        return measured

    simulation.disturbance = lagging
    tolerance = (JointToleranceData("y", position=0.01),)
    request_id = simulation.send(GoalData(RequestData(JOINTS, tuple(map(PointData, PATH))),
                                          path_tolerance=tolerance))
    at, result = simulation.run_until_result(request_id)
    assert result.error_code is ErrorCode.PATH_TOLERANCE_VIOLATED
    assert result.error_string.startswith("path_tolerance: joint 'y' position error")
    aborted = simulation.event(request_id, Outcome.ABORTED)
    assert at >= float(aborted.values["at_rest_time"]) - 1e-9     # result after the stop
    final = simulation.messages[-1]
    assert np.all(final.velocities == 0) and np.all(final.accelerations == 0)
    assert not np.allclose(final.positions, PATH[-1])            # stopped on the way
    # the stop starts from the measured state (as a tracking-error abort's): within the
    # limits and jerk-continuous from there
    after = messages_after(simulation, aborted.time)
    times = np.array([m.stamp + m.time_from_start[0] for m in after])
    values = np.stack([np.array([getattr(m, name)[0] for m in after])
                       for name in ("positions", "velocities", "accelerations")])
    assert_stream_within_limits(simulation, times, values)
    assert jerk_steps(times, values[2]).max() < 0.05 * simulation.parameters.limit_table[2].min()


@pytest.mark.parametrize("tolerance, code", [(0.05, ErrorCode.SUCCESSFUL),
                                             (0.001, ErrorCode.GOAL_TOLERANCE_VIOLATED)])
def test_the_goal_tolerance_is_checked_within_the_goal_time_tolerance(tolerance, code):
    simulation = GoalSimulation()
    offset = np.array([0.0, 0.0, 0.01])         # z settles 1 cm off
    simulation.disturbance = lambda now, commanded: commanded + offset
    goal = GoalData(RequestData(JOINTS, tuple(map(PointData, PATH))),
                    goal_tolerance=(JointToleranceData("z", position=tolerance),),
                    goal_time_tolerance=0.25)
    request_id = simulation.send(goal)
    at, result = simulation.run_until_result(request_id)
    assert result.error_code is code
    completed = simulation.event(request_id, Outcome.COMPLETED)
    if code is ErrorCode.SUCCESSFUL:
        assert at == pytest.approx(completed.time, abs=2 * simulation.period)
    else:
        assert at == pytest.approx(completed.time + 0.25, abs=2 * simulation.period)
        assert "goal_tolerance: joint 'z' position error 0.01" in result.error_string


def test_cancel_is_the_smooth_stop_and_the_result_follows_at_rest():
    simulation = GoalSimulation(publish_rate=500.0)
    request_id = simulation.send(GoalData(RequestData(JOINTS, tuple(map(PointData, PATH)))))
    simulation.run(2.0)
    simulation.goals.cancel(request_id, simulation.now)
    simulation.collect()
    cancelled = simulation.event(request_id, Outcome.CANCELLED)
    at_rest = float(cancelled.values["at_rest_time"])
    assert request_id not in simulation.results          # not before the stop ends
    at, result = simulation.run_until_result(request_id)
    assert result.status is GoalStatus.CANCELED and at >= at_rest - 1e-9
    times, values = simulation.stream()
    assert_stream_within_limits(simulation, times, values)
    assert jerk_steps(times, values[2]).max() < 0.05 * simulation.parameters.limit_table[2].min()
    assert_each_request_ends_once(simulation)


def test_a_new_goal_during_a_motion_is_spliced_and_the_previous_one_aborted_superseded():
    simulation = GoalSimulation(publish_rate=500.0)
    first = simulation.send(GoalData(RequestData(JOINTS, tuple(map(PointData, PATH)))))
    simulation.run(2.0)
    onward = [[0.3, 0.2, 0.2], [0.6, 0.3, 0.0]]
    second = simulation.send(GoalData(moveit_like(onward, points=5)))
    _, result = simulation.run_until_result(first)
    assert result.status is GoalStatus.ABORTED and result.error_code is ErrorCode.INVALID_GOAL
    assert result.error_string.startswith("superseded")
    _, result = simulation.run_until_result(second)
    assert result.status is GoalStatus.SUCCEEDED
    assert simulation.event(second, Outcome.PLANNED).values["start"] == "running plan"
    times, values = simulation.stream()
    assert jerk_steps(times, values[2]).max() < 0.05 * simulation.parameters.limit_table[2].min()
    assert_each_request_ends_once(simulation)


def test_a_topic_request_supersedes_a_goal_on_the_same_queue():
    simulation = GoalSimulation()
    goal = simulation.send(GoalData(RequestData(JOINTS, tuple(map(PointData, PATH)))))
    simulation.run(1.0)
    topic = simulation.submit([[0.2, 0.2, 0.2]])
    _, result = simulation.run_until_result(goal)
    assert result.error_string.startswith("superseded")
    simulation.run_until_idle()
    assert simulation.outcomes(topic)[-1] is Outcome.COMPLETED


@pytest.mark.parametrize("tolerances, field", [
    ((JointToleranceData("q", position=0.1),), "path_tolerance[0].name: unknown joint 'q'"),
    ((JointToleranceData("x"), JointToleranceData("x")), "path_tolerance[1].name"),
    ((JointToleranceData("x", velocity=float("nan")),), "path_tolerance[0].velocity"),
])
def test_bad_tolerances_are_invalid_goal_naming_the_field(tolerances, field):
    simulation = GoalSimulation()
    request_id = simulation.send(GoalData(RequestData(JOINTS, (PointData(PATH[1]),)),
                                          path_tolerance=tolerances))
    _, result = simulation.results[request_id]
    assert result.error_code is ErrorCode.INVALID_GOAL and field in result.error_string
    assert simulation.outcomes(request_id) == [Outcome.REJECTED]


def test_tolerance_values_zero_default_negative_none_positive_given():
    defaults = default_tolerances(0.02, 3)
    given = (JointToleranceData("y", position=-1, velocity=0.5),
             JointToleranceData("z", position=0.1, acceleration=-1))
    table = resolve_tolerances(given, JOINTS, defaults, "path_tolerance").table
    assert table[0].tolist() == [0.02, np.inf, 0.1]
    assert table[1].tolist() == [np.inf, 0.5, np.inf]
    assert np.all(np.isinf(table[2]))
    error = np.array([[0.019, 5.0, 0.0], [9.0, 0.6, np.nan], [np.nan] * 3])
    assert first_violation(resolve_tolerances(given, JOINTS, defaults, "p"), error, JOINTS,
                           "p") == "p: joint 'y' velocity error 0.6 beyond 0.5"
    assert not default_tolerances(0.0, 3).checked
