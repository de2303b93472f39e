"""The stream schedule: what is published at clock time t, and the whole-plan sampling.

The independent computation is scipy's PPoly of the trajectory (``as_ppoly``) evaluated
at stamp + time_from_start, whatever the tick times were.
"""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from traj5455_ros.core import interpolate
from traj5455_ros.runtime.stream import (TICK_PHASE, PollSchedule, StreamSchedule, grid_index,
                                       sample_segments)
from traj5455_ros.runtime.timeline import Segment, Timeline

JOINTS = ("a", "b")
PERIOD = 0.01
START = 2.0


@pytest.fixture(scope="module")
def trajectory():
    positions = np.array([[0.0, 0.0], [0.1, -0.2], [0.3, 0.1], [0.2, 0.4], [0.5, 0.5]])
    return interpolate(positions, [0.4, 0.3, 0.5, 0.4])


def timeline_with(trajectory, start=START):
    timeline = Timeline(len(JOINTS))
    timeline.splice(start, [Segment(trajectory, start, 1)])
    return timeline


def expected(trajectory, times, start=START):
    """(3, K, J) from the PPoly, rest state outside the trajectory."""
    ppoly = trajectory.as_ppoly()
    local = np.clip(np.asarray(times) - start, 0, trajectory.duration)
    values = np.stack([ppoly(local, nu) for nu in range(3)])
    values[1:, np.asarray(times) >= start + trajectory.duration] = 0.0
    return values


@given(st.lists(st.floats(0.0, 0.03), min_size=5, max_size=80), st.integers(1, 4))
def test_setpoints_are_the_plan_at_stamp_plus_time_from_start_for_any_tick_times(
        trajectory, gaps, window):
    # jittered ticks (late by up to three periods): each message is still exact, on the
    # grid, and where two windows overlap they hold the same samples
    schedule = StreamSchedule(JOINTS, PERIOD, window)
    timeline = timeline_with(trajectory)
    sent = {}       # grid index -> positions sent for it
    for now in START + np.cumsum(gaps):
        message = schedule.setpoints(timeline, now)
        if message is None:
            break
        assert message.stamp <= now + 1e-12 and now < message.stamp + PERIOD
        assert message.stamp / PERIOD == pytest.approx(round(message.stamp / PERIOD), abs=1e-9)
        # the state at the stamp, then the window ahead
        assert np.allclose(message.time_from_start, PERIOD * np.arange(window + 1))
        for offset, positions in zip(message.time_from_start, message.positions):
            index = round((message.stamp + offset) / PERIOD)
            assert np.array_equal(sent.setdefault(index, positions), positions)
        values = expected(trajectory, message.stamp + message.time_from_start)
        for got, want in zip((message.positions, message.velocities, message.accelerations),
                             values):
            assert np.allclose(got, want, rtol=0, atol=1e-12)


def test_one_final_message_at_rest_then_silence_until_the_next_motion(trajectory):
    schedule = StreamSchedule(JOINTS, PERIOD, 2)
    timeline = timeline_with(trajectory)
    end = START + trajectory.duration
    ticks = START + PERIOD * np.arange(int((trajectory.duration + 0.5) / PERIOD))
    messages = [(now, schedule.setpoints(timeline, now)) for now in ticks]
    published = [(now, m) for now, m in messages if m is not None]
    final_now, final = published[-1]
    assert final_now + PERIOD >= end - 1e-12 and end > published[-2][0] + PERIOD
    assert np.allclose(final.positions, trajectory.evaluate(trajectory.duration), atol=1e-12)
    assert np.all(final.velocities == 0) and np.all(final.accelerations == 0)
    assert all(m is None for now, m in messages if now > final_now)
    # a new motion restarts the stream
    timeline.splice(end + 1.0, [Segment(trajectory, end + 1.0, 2)])
    assert schedule.setpoints(timeline, end + 1.0) is not None


def test_a_late_tick_after_the_end_still_sends_the_final_message(trajectory):
    schedule = StreamSchedule(JOINTS, PERIOD, 1)
    timeline = timeline_with(trajectory)
    late = START + trajectory.duration + 0.5
    timeline.advance(late)      # the planner drops ended segments before streaming
    message = schedule.setpoints(timeline, late)
    assert np.allclose(message.positions[0], trajectory.evaluate(trajectory.duration))
    assert schedule.setpoints(timeline, late + PERIOD) is None


def test_nothing_is_streamed_before_anything_was_planned():
    assert StreamSchedule(JOINTS, PERIOD, 1).setpoints(Timeline(2), 0.0) is None


def test_committed_time_is_the_latest_point_sent(trajectory):
    # a consumer may run a whole window when the next message is late
    schedule = StreamSchedule(JOINTS, PERIOD, 3)
    timeline = timeline_with(trajectory)
    schedule.setpoints(timeline, START + 0.5)
    schedule.setpoints(timeline, START + 0.2)     # an out-of-order tick does not go back
    assert schedule.committed_time == pytest.approx(START + 0.5 + 3 * PERIOD)


def test_whole_plan_sampling_covers_start_to_exact_end(trajectory):
    stop = interpolate(np.stack([trajectory.evaluate(trajectory.duration)] * 2), [0.25])
    segments = [Segment(trajectory, START, 1), Segment(stop, START + trajectory.duration, 1)]
    plan = sample_segments(segments, JOINTS, PERIOD)
    total = trajectory.duration + stop.duration
    assert plan.stamp == START
    assert plan.time_from_start[0] == 0 and plan.time_from_start[-1] == pytest.approx(total)
    steps = np.diff(plan.time_from_start)
    assert np.all(steps > 1e-3 * PERIOD) and np.all(steps <= PERIOD + 1e-12)
    inside = plan.time_from_start <= trajectory.duration
    want = expected(trajectory, START + plan.time_from_start[inside])
    assert np.allclose(plan.positions[inside], want[0], atol=1e-12)
    assert np.allclose(plan.velocities[inside], want[1], atol=1e-12)


def test_timeline_rests_between_and_after_segments_and_splices_cut(trajectory):
    timeline = timeline_with(trajectory)
    end = START + trajectory.duration
    final = trajectory.evaluate(trajectory.duration)
    # before the first segment: its start position, at rest
    assert np.allclose(timeline.state(0.0)[0], trajectory.evaluate(0.0))
    assert np.all(timeline.state(end + 3)[1:] == 0)
    assert np.allclose(timeline.state(end + 3)[0], final)
    # a splice at t cuts the running segment there and reports whose it was
    cut = START + 0.7
    affected = timeline.splice(cut, [Segment(trajectory, cut, 2)])
    assert affected == {1}
    assert timeline.segments[0].end_time == cut < START + trajectory.duration
    assert np.allclose(timeline.state(cut)[0], trajectory.evaluate(0.0))
    assert timeline.end_time == pytest.approx(cut + trajectory.duration)
    ended = timeline.advance(cut + 0.1)
    assert [s.request_id for s in ended] == [1] and timeline.request_ids() == {2}


def _woken(schedule, start, lateness):
    """Clock times of a thread that sleeps until each ``next_wake`` and wakes
    ``lateness[k]`` s after it; (wake-up times, the grid indices it ticked)."""
    now, wakes, ticked = start, [], []
    for late in lateness:
        now = schedule.next_wake(now) + late
        wakes.append(now)
        if schedule.tick_due(now):
            ticked.append(grid_index(now, schedule.period))
    return np.array(wakes), ticked


@given(start=st.floats(0.0, 1e4), rate=st.sampled_from([50.0, 100.0, 250.0, 1000.0]),
       polls=st.integers(1, 8), seed=st.integers(0, 2**32 - 1))
def test_ticks_stamp_consecutive_grid_times_while_late_by_less_than_a_period(
        start, rate, polls, seed):
    period = 1.0 / rate
    lateness = np.random.default_rng(seed).uniform(0.0, 0.9 * (1 - TICK_PHASE) * period, 200)
    wakes, ticked = _woken(PollSchedule(period, polls), start, lateness)
    assert np.all(np.diff(wakes) > 0)
    assert np.array_equal(np.diff(ticked), np.ones(len(ticked) - 1))


@given(start=st.floats(0.0, 1e4), polls=st.integers(1, 8), seed=st.integers(0, 2**32 - 1))
def test_however_late_the_thread_no_two_ticks_share_a_stamp(start, polls, seed):
    period = 0.01
    lateness = np.random.default_rng(seed).exponential(0.5 * period, 300)
    wakes, ticked = _woken(PollSchedule(period, polls), start, lateness)
    assert np.all(np.diff(ticked) >= 1)
    # and a period with a wake-up in it has its tick
    assert set(ticked) == {grid_index(t, period) for t in wakes}


def test_on_time_the_thread_wakes_polls_per_tick_times_a_period_just_after_each_grid_time():
    period, polls = 0.01, 4
    wakes, ticked = _woken(PollSchedule(period, polls), 3.0, np.zeros(40))
    assert np.allclose(np.diff(wakes), period / polls)
    tick_wakes = wakes[[grid_index(t, period / polls) % polls == 0 for t in wakes]]
    assert np.allclose(tick_wakes % period, TICK_PHASE * period)
    assert len(ticked) == 10
