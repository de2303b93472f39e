"""Splicing: where a new motion starts, how the request joins it, and C3 continuity.

Continuity is checked against the running trajectory itself: the new motion's position,
velocity, acceleration and jerk at its start equal the running plan's at the splice.
"""

import numpy as np
import pytest

from traj5455_ros.core import BoundaryState, interpolate
from traj5455_ros.core.errors import InfeasibleError, PlanningError
from traj5455_ros.core.timing import plan_min_time
from traj5455_ros.runtime.job import DIRECT, VIA_STOP, run_job
from traj5455_ros.runtime.parameters import PlannerParameters
from traj5455_ros.runtime.request import Request
from traj5455_ros.runtime.splice import (LAST_COMMAND, MEASURED, REQUEST, RUNNING_PLAN,
                                         SpliceLead, StartState, join, planning_job,
                                         remaining_durations, start_state)
from traj5455_ros.runtime.timeline import Segment, Timeline

PARAMETERS = PlannerParameters.from_values({"worker": "thread"})
LIMITS = PARAMETERS.limit_table
PATH = np.array([[0.0, 0.0, 0.0], [0.1, 0.05, 0.1], [0.25, 0.15, 0.2], [0.45, 0.27, 0.2],
                 [0.7, 0.42, 0.0]])


@pytest.fixture(scope="module")
def running():
    return plan_min_time(PATH, PARAMETERS.limits).trajectory


def request(positions, times=None, start=None):
    return Request(np.asarray(positions, dtype=float), times, start, BoundaryState())


def moving_timeline(trajectory, start=0.0):
    timeline = Timeline(3)
    timeline.splice(start, [Segment(trajectory, start, 1)])
    return timeline


def test_during_a_motion_the_start_is_the_running_plan_a_lead_ahead(running):
    timeline = moving_timeline(running)
    start = start_state(timeline, np.zeros(3), request(PATH[2:]), now=1.0, lead=0.2)
    assert start.source == RUNNING_PLAN and start.time == pytest.approx(1.2)
    assert np.allclose(start.kinematics, running.kinematics(1.2), atol=1e-12)
    assert np.any(start.kinematics[3] != 0)      # a jerk to impose


def test_idle_sources_measured_then_last_command_then_the_request(running):
    timeline = moving_timeline(running)
    end = running.duration
    timeline.advance(end + 1)
    user_start = BoundaryState([0.1, 0, 0], [0.2, 0, 0])
    measured = start_state(timeline, np.array([0.7, 0.4, 0.01]), request(PATH, start=user_start),
                           now=end + 1, lead=0.2)
    assert measured.source == MEASURED and measured.time == end + 1
    assert np.allclose(measured.kinematics, [[0.7, 0.4, 0.01], [0.1, 0, 0], [0.2, 0, 0], [0, 0, 0]])
    commanded = start_state(timeline, None, request(PATH), now=end + 1, lead=0.2)
    assert commanded.source == LAST_COMMAND
    assert np.allclose(commanded.position, PATH[-1], atol=1e-12)
    fresh = start_state(Timeline(3), None, request(PATH), now=0.0, lead=0.2)
    assert fresh.source == REQUEST and np.array_equal(fresh.position, PATH[0])


def rest_start(position, source=MEASURED):
    state = np.zeros((4, 3))
    state[0] = position
    return StartState(0.0, state, source)


# (request positions, times, start position, expected via points, expected durations)
JOINS = [
    # minimum time, first point within the tolerance: replaced by the start
    ([[0, 0, 0.0005], [1, 1, 1]], None, [0, 0, 0], [[0, 0, 0], [1, 1, 1]], None),
    # minimum time, first point far: the start is prepended
    ([[0.5, 0, 0], [1, 1, 1]], None, [0, 0, 0], [[0, 0, 0], [0.5, 0, 0], [1, 1, 1]], None),
    # a single far point: go there
    ([[1, 1, 1]], None, [0, 0, 0], [[0, 0, 0], [1, 1, 1]], None),
    # user timing from 0 with the first point near: replaced, durations from the times
    ([[0, 0, 0], [1, 1, 1], [2, 2, 2]], [0.0, 1.0, 3.0], [0, 0, 0.0002],
     [[0, 0, 0.0002], [1, 1, 1], [2, 2, 2]], [1.0, 2.0]),
    # user timing with a positive first time: that is the time to reach the first point
    ([[1, 1, 1], [2, 2, 2]], [0.5, 1.5], [0, 0, 0], [[0, 0, 0], [1, 1, 1], [2, 2, 2]],
     [0.5, 1.0]),
]


@pytest.mark.parametrize("positions, times, origin, via_points, durations", JOINS)
def test_join_rules(positions, times, origin, via_points, durations):
    times = None if times is None else np.array(times)
    joined, joined_durations = join(request(positions, times), rest_start(origin), 0.001)
    assert np.allclose(joined, via_points)
    if durations is None:
        assert joined_durations is None
    else:
        assert np.allclose(joined_durations, durations)


@pytest.mark.parametrize("positions, times, words", [
    ([[0, 0, 0.0005]], None, ["points", "nothing to move"]),
    ([[0.5, 0, 0], [1, 1, 1]], [0.0, 1.0], ["points[0].time_from_start", "positive"]),
])
def test_join_refuses_what_it_cannot_mean(positions, times, words):
    times = None if times is None else np.array(times)
    with pytest.raises(PlanningError) as raised:
        join(request(positions, times), rest_start([0, 0, 0]), 0.001)
    for word in words:
        assert word in str(raised.value)


def test_lead_covers_the_slowest_recent_plan_and_at_least_doubles_a_late_one():
    lead = SpliceLead(0.01)
    assert lead.lead() == pytest.approx(2 * 0.05 + 0.01)    # assumed before any plan
    for seconds in (0.001, 0.002):
        lead.record(seconds)
    assert lead.lead() == pytest.approx(0.02)               # floor: two periods
    lead.record(0.3)
    assert lead.lead() == pytest.approx(0.61)
    assert lead.lead(late=0.61) == pytest.approx(2 * 0.61)  # as late again: twice as long
    lead.record(0.9)        # the late plan took longer than its lead: measured, not doubled
    assert lead.lead(late=0.61) == pytest.approx(2 * 0.9 + 0.01)


def check_spliced(result, running, splice_time):
    """The motion continues the running plan C3, stays within limits, ends at rest."""
    assert result.error is None, result.error
    pieces = [trajectory for _, trajectory in result.motion.pieces]
    assert np.allclose(pieces[0].kinematics(0.0), running.kinematics(splice_time),
                       rtol=0, atol=1e-9)
    for before, after in zip(pieces, pieces[1:]):
        assert np.allclose(before.kinematics(before.duration), after.kinematics(0.0), atol=1e-9)
    for trajectory in pieces:
        assert np.all(trajectory.peaks().as_array() <= LIMITS * (1 + 1e-9))
    assert np.allclose(pieces[-1].kinematics(pieces[-1].duration)[1:], 0, atol=1e-9)


@pytest.mark.parametrize("fraction, targets", [
    (0.3, [[0.5, 0.5, 0.3], [0.9, 0.6, 0.0]]),
    (0.6, [[0.2, 0.1, 0.0]]),
    (0.45, [[0.8, 0.3, 0.25], [0.6, 0.1, 0.1], [0.9, 0.2, 0.0]]),
])
def test_a_spliced_plan_continues_position_velocity_acceleration_and_jerk(running, fraction,
                                                                          targets):
    splice_time = fraction * running.duration
    start = StartState(splice_time, running.kinematics(splice_time), RUNNING_PLAN)
    result = run_job(planning_job(7, request(targets), start, PARAMETERS))
    check_spliced(result, running, splice_time)


def test_the_start_carries_the_running_plans_timing_from_the_splice_on(running):
    timeline = moving_timeline(running, start=2.0)
    expected = np.diff(np.append(1.0, running.breakpoints[running.breakpoints > 1.0]))
    np.testing.assert_allclose(remaining_durations(timeline, 3.0), expected, rtol=1e-12)
    assert remaining_durations(timeline, 3.0).sum() == pytest.approx(running.duration - 1.0)
    start = start_state(timeline, None, request(PATH[1:]), now=2.8, lead=0.2)
    np.testing.assert_allclose(start.remaining_durations, expected, rtol=1e-9)
    assert remaining_durations(timeline, 2.0 + running.duration + 1.0) is None
    idle = start_state(Timeline(3), None, request(PATH), now=0.0, lead=0.2)
    assert idle.remaining_durations is None


@pytest.mark.parametrize("via, offset", [(None, 0.3), (None, 1.0), (None, 1.55), (None, 2.6),
                                         (1, 0.0), (2, 0.0), (2, 1e-3), (3, 1e-3)])
def test_resending_the_remaining_via_points_splices_directly_and_no_slower(running, via,
                                                                           offset):
    # a timing certainly exists (the running plan's own); the warm start guarantees it
    splice_time = offset if via is None else running.breakpoints[via] + offset
    resent = request(PATH[running.breakpoints > splice_time])
    start = start_state(moving_timeline(running), None, resent, now=splice_time, lead=0.0)
    job = planning_job(12, resent, start, PARAMETERS)
    np.testing.assert_allclose(job.initial_durations.sum(), running.duration - splice_time,
                               rtol=1e-12)
    result = run_job(job)
    check_spliced(result, running, splice_time)
    assert result.motion.splice == DIRECT
    assert [kind for kind, _ in result.motion.pieces] == ["motion"]
    assert result.motion.duration <= (running.duration - splice_time) * (1 + 1e-6)


def test_only_a_request_as_long_as_the_rest_of_the_running_plan_gets_its_timing(running):
    start = start_state(moving_timeline(running), None, request(PATH[2:]), now=1.0, lead=0.0)
    other_count = planning_job(13, request(PATH[3:]), start, PARAMETERS)
    assert other_count.initial_durations is None
    user_timing = planning_job(14, request(PATH[1:], np.array([1.0, 2.0, 3.0, 4.0])), start,
                               PARAMETERS)
    assert user_timing.initial_durations is None


def test_a_splice_without_a_direct_timing_goes_via_a_stop(running, monkeypatch):
    # the optimizer often finds no timing from a moving state to via points close ahead
    # (in a random scan ~40 % of splices); a test double answers so for this one
    from traj5455_ros.runtime import job as job_module
    real = job_module.plan_min_time

    def plan_min_time(positions, limits, method, start, end, cost, **options):
        if np.any(start.derivatives(3, "start")):
            raise InfeasibleError("limits: no timing (test double)")
        return real(positions, limits, method, start, end, cost, **options)

    monkeypatch.setattr(job_module, "plan_min_time", plan_min_time)
    splice_time = 0.5 * running.duration
    start = StartState(splice_time, running.kinematics(splice_time), RUNNING_PLAN)
    result = run_job(planning_job(8, request([[0.5, 0.5, 0.3], [0.9, 0.6, 0.0]]), start,
                                  PARAMETERS))
    assert result.motion.splice == VIA_STOP
    assert [kind for kind, _ in result.motion.pieces] == ["stop", "motion"]
    check_spliced(result, running, splice_time)
    # a user timing or an idle start never goes via a stop: the error is the answer
    idle = run_job(planning_job(9, request([[0.5, 0.5, 0.3]]), StartState(
        0.0, running.kinematics(splice_time), "measured"), PARAMETERS))
    assert idle.motion is None and "test double" in idle.error


def test_a_moving_end_state_gets_a_stop_appended():
    end = BoundaryState([0.1, 0.0, 0.0], [0.0, 0.0, 0.0])
    job = planning_job(9, Request(PATH, None, None, end), rest_start(PATH[0]), PARAMETERS)
    result = run_job(job)
    kinds = [kind for kind, _ in result.motion.pieces]
    assert kinds == ["motion", "stop"] and result.motion.splice == DIRECT
    motion, stop = (trajectory for _, trajectory in result.motion.pieces)
    assert np.allclose(motion.kinematics(motion.duration)[1], [0.1, 0, 0], atol=1e-9)
    assert np.allclose(motion.kinematics(motion.duration), stop.kinematics(0.0), atol=1e-9)


def test_a_user_timing_beyond_the_limits_is_rejected_naming_joint_and_quantity():
    too_fast = request(PATH[:3], np.array([0.0, 0.1, 0.2]))
    result = run_job(planning_job(10, too_fast, rest_start(PATH[0]), PARAMETERS))
    assert result.motion is None
    assert "time_from_start" in result.error and "max_" in result.error
    slow = request(PATH[:3], np.array([0.0, 4.0, 8.0]))
    result = run_job(planning_job(11, slow, rest_start(PATH[0]), PARAMETERS))
    reference = interpolate(PATH[:3], [4.0, 4.0])
    assert np.allclose(result.motion.pieces[0][1].evaluate([1.0, 5.0]),
                       reference.evaluate([1.0, 5.0]))
