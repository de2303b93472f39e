"""Smooth stops: jerk-continuous from the moving state, at rest at the end, within limits.

States come from minimum-time plans (which touch their limits) at random instants. The
limit check is independent of the exact-peak code: dense sampling of the stop.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from random_paths import millimetre_walks
from traj5455_ros.core import BoundaryState, Limits, interpolate
from traj5455_ros.core.errors import InfeasibleError
from traj5455_ros.core.timing import plan_min_time
from traj5455_ros.core.stop import at_rest, first_stop, plan_stop, smoothest_stop

LIMITS = np.array([[0.225] * 3, [2.4] * 3, [2.4] * 3])


def dense_peaks(trajectory, samples=4001):
    t = np.linspace(0, trajectory.duration, samples)
    return np.stack([np.abs(trajectory.evaluate(t, d)).max(axis=0) for d in (1, 2, 3)])


@st.composite
def plans_and_instants(draw):
    """A within-limits minimum-time plan and an instant of it."""
    plan = plan_min_time(draw(millimetre_walks(3, (3, 6), 200)), Limits(*LIMITS))
    fraction = draw(st.floats(0.02, 0.98))
    return plan.trajectory, fraction * plan.trajectory.duration


@settings(max_examples=25)
@given(plans_and_instants())
def test_stop_continues_the_state_and_ends_at_rest_within_the_limits(plan_and_instant):
    # the guarantee is first_stop's: a stop from the first instant that admits one (in
    # a scan of 1800 such states, 3 had to wait a tick or more)
    trajectory, instant = plan_and_instant
    times = list(np.arange(instant, trajectory.duration, 0.01)) + [trajectory.duration]
    start, stop = first_stop(trajectory.kinematics, times, LIMITS)
    if stop is None:
        assert at_rest(trajectory.kinematics(start), LIMITS)
        return
    state = trajectory.kinematics(start)
    # C3 with the motion it interrupts: position, velocity, acceleration and jerk
    assert np.allclose(stop.kinematics(0.0), state, rtol=0, atol=1e-9)
    assert np.allclose(stop.kinematics(stop.duration)[1:], 0, atol=1e-9)
    # jerk continuous inside too: across the knot of its two quintics it changes no more
    # than the snap allows (a jerk step would not shrink with the gap)
    knot, gap = stop.knots[1], 1e-7 * stop.duration
    jerk = stop.evaluate([knot - gap, knot + gap], 3)
    snap = np.abs(stop.evaluate([knot - gap, knot + gap], 4)).max(axis=0)
    assert np.all(np.abs(jerk[1] - jerk[0]) <= 2 * gap * snap + 1e-9 * LIMITS[2])
    assert np.all(dense_peaks(stop) <= LIMITS * (1 + 1e-9))
    assert np.all(stop.peaks().as_array() <= LIMITS * (1 + 1e-9))


def test_the_rest_point_minimizes_the_jerk_integral():
    state = np.array([[0.1, 0.2, 0.0], [0.15, -0.1, 0.05], [0.5, 0.3, -1.0], [1.0, 0.0, 2.0]])
    duration = 0.8
    best = smoothest_stop(state, duration)
    rest = best.evaluate(duration)

    def jerk_integral(end):   # trapezoid on a fine grid: independent of the exact form
        moved = interpolate(np.stack([state[0], end]), [duration], "5455",
                            start=BoundaryState(*state[1:]))
        t = np.linspace(0, duration, 20001)
        squared = moved.evaluate(t, 3) ** 2
        return np.sum((squared[1:] + squared[:-1]) / 2 * np.diff(t)[:, None], axis=0)

    optimal = jerk_integral(rest)
    for shift in ([1e-3, 0, 0], [0, -1e-3, 0], [0, 0, 1e-3]):
        assert np.all(jerk_integral(rest + np.array(shift)) >= optimal - 1e-9)
        assert np.any(jerk_integral(rest + np.array(shift)) > optimal)


def test_a_state_at_rest_needs_no_stop():
    state = np.zeros((4, 3))
    state[0] = [0.3, 0.1, 0.2]
    assert plan_stop(state, LIMITS) is None


def test_a_state_leaving_its_limit_has_no_stop_there_and_first_stop_waits():
    # acceleration at its limit with the jerk pushing it further: no trajectory from this
    # state stays within the limits, so the stop must start later along the motion
    stuck = np.array([[0.0] * 3, [0.1, 0, 0], [2.4, 0, 0], [2.4, 0, 0]])
    with pytest.raises(InfeasibleError, match="stop"):
        plan_stop(stuck, LIMITS)
    easy = np.array([[0.0] * 3, [0.1, 0, 0], [0.5, 0, 0], [0.0, 0, 0]])
    states = {0.0: stuck, 0.01: stuck, 0.02: easy}
    start, stop = first_stop(states.__getitem__, [0.0, 0.01, 0.02], LIMITS)
    assert start == 0.02 and stop is not None
    assert np.allclose(stop.kinematics(0.0), easy, atol=1e-9)


def test_first_stop_falls_back_on_the_end_of_the_motion():
    stuck = np.array([[0.0] * 3, [0.1, 0, 0], [2.4, 0, 0], [2.4, 0, 0]])
    rest = np.zeros((4, 3))
    states = {0.0: stuck, 1.0: rest}
    assert first_stop(states.__getitem__, [0.0, 1.0], LIMITS) == (1.0, None)
    with pytest.raises(InfeasibleError):
        first_stop(lambda t: stuck, [0.0, 0.5], LIMITS)
