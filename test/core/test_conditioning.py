"""Wide duration ranges, extreme timings, long sequences: what is returned is continuous and
within its own peaks to 1e-9, and what cannot be is refused naming the durations.

The independent check is exact rational arithmetic on the exported PPoly: each piece's
polynomial at the float width of its interval, against the next piece's start.
"""

from fractions import Fraction
from math import factorial

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from traj5455_ros.core import (BoundaryState, Limits, PlanningError, interpolate, peak_ratios,
                              plan_min_time)
from traj5455_ros.core.methods import METHODS

TOLERANCE = 1e-9


def exact_jumps(trajectory, order):
    """(P-1, J) |left end - right start| of the order-th derivative, exactly, and the
    largest |value| seen on 33 samples of the two pieces beside each knot (at least 1e-15
    of the joint's largest)."""
    ppoly = trajectory.as_ppoly()
    c, x = ppoly.c, ppoly.x
    degree = c.shape[0] - 1
    pieces, joints = c.shape[1], c.shape[2]
    jumps = np.zeros((pieces - 1, joints))
    for p in range(pieces - 1):
        width = Fraction(x[p + 1]) - Fraction(x[p])     # what the PPoly evaluates at
        for j in range(joints):
            end = sum(Fraction(c[degree - i, p, j]) * Fraction(factorial(i),
                                                                factorial(i - order))
                      * width ** (i - order) for i in range(order, degree + 1))
            start = Fraction(c[degree - order, p + 1, j]) * factorial(order)
            jumps[p, j] = float(abs(end - start))
    samples = np.abs(np.stack([ppoly(np.linspace(a, b, 33), nu=order)
                               for a, b in zip(x[:-1], x[1:])])).max(axis=1)   # (P, J)
    # the solve's rounding is relative to the joint's whole motion: next to it, a knot
    # where the joint moves 1e-15 of that is not a scale of its own
    return jumps, np.maximum(np.maximum(samples[:-1], samples[1:]), 1e-15 * samples.max(axis=0))


def assert_continuous(trajectory):
    for order in range(4):
        jumps, scale = exact_jumps(trajectory, order)
        held = trajectory.layout.continuity >= order
        assert np.all(jumps[held] <= TOLERANCE * scale[held]), order


@pytest.mark.parametrize("method, num_points", [
    # 5455's and 545's undamped mode grows along uneven timings: 50 such points already
    # cancel beyond 1e-9 (and are refused, as the next test checks)
    ("5455", 20), ("545", 20), ("5555", 200), ("bspl5j", 200), ("spl3j", 200)])
def test_durations_from_a_millisecond_to_a_quarter_hour(method, num_points):
    rng = np.random.default_rng(3)
    # neighbours within a factor 10, the whole range within 1e6
    durations = 10.0 ** np.clip(np.cumsum(rng.uniform(-1, 1, num_points - 1)), -3, 3)
    positions = rng.normal(size=(num_points, 3))
    trajectory = interpolate(positions, durations, method)
    assert np.allclose(trajectory.evaluate(trajectory.breakpoints), positions, atol=1e-9)
    assert np.all(np.isfinite(trajectory.peaks().as_array()))
    assert_continuous(trajectory)


@given(seed=st.integers(0, 2**32 - 1), exponent=st.floats(0, 14),
       method=st.sampled_from(["5455", "545", "5555", "bspl5j", "434"]))
def test_a_timing_is_continuous_to_1e9_or_refused_naming_the_durations(seed, exponent,
                                                                        method):
    rng = np.random.default_rng(seed)
    durations = rng.uniform(0.5, 2.0, 7)
    durations[rng.integers(7)] /= 10.0 ** exponent
    positions = rng.normal(size=(8, 2))
    try:
        trajectory = interpolate(positions, durations * 10.0 ** rng.uniform(-4, 4), method)
    except PlanningError as error:
        assert str(error).startswith("durations: ")
        return
    assert_continuous(trajectory)


@pytest.mark.parametrize("seed", [0, 2])
def test_the_exported_trajectory_stays_within_the_peaks_it_reports(seed):
    # A short piece at the end of a long trajectory: the PPoly holds it as the difference
    # of two large knot times, which must be the duration the peaks were computed with
    # (holding the duration asked for instead, the PPoly exceeded them by 2e-7).
    rng = np.random.default_rng(seed)
    durations = 1e5 * np.cumprod(rng.uniform(0.4, 0.6, 30))     # 5e4 s down to ~1e-4 s
    trajectory = interpolate(rng.normal(size=(31, 6)), durations, "545")
    peaks = trajectory.peaks()
    limits = Limits(peaks.velocity, peaks.acceleration, peaks.jerk)
    assert np.all(peak_ratios(trajectory, limits) <= 1.0)
    ppoly = trajectory.as_ppoly()
    for order, limit in zip((1, 2, 3), limits.per_joint(6)):
        for a, b in zip(trajectory.knots[:-1], trajectory.knots[1:]):
            times = np.linspace(a, b, 65)
            for sampled in (ppoly(times, nu=order), trajectory.evaluate(times, order)):
                assert np.all(np.abs(sampled) <= limit * (1 + TOLERANCE)), order


@pytest.mark.parametrize("durations", [[1e-70, 1, 1], [1, 1e-300, 1], [1, 1e6, 1e-6],
                                       [1e300, 1e300, 1]])
def test_degenerate_timings_are_refused_naming_the_durations(durations):
    with pytest.raises(PlanningError, match="^durations: "):
        interpolate([[0.0], [1.0], [2.0], [3.0]], durations)


@pytest.mark.parametrize("method, points", [(method, points) for method in METHODS
                                            for points in (10, 30)]
                         + [("5455", 200), ("5555", 200)])
def test_a_straight_line_at_constant_speed_plans(method, points):
    # its acceleration is ~1e-8 beside a largest 2.4 mid-path, where the knots meet to
    # rounding (1.7e-16): refused before as "too uneven", a FollowJointTrajectory goal
    # of 30 samples along a line among them
    start = np.array([0.123456, 0.987654, 0.0456])
    positions = np.linspace(start, start + [0.0, -0.9, 0.0], points)
    limits = Limits(0.225, 2.4, 2.4)
    plan = plan_min_time(positions, limits, method=method)
    assert peak_ratios(plan.trajectory, limits).max() <= 1 + 1e-9
    assert np.allclose(plan.trajectory.evaluate(plan.trajectory.knots, 0)[:, [0, 2]],
                       start[[0, 2]], rtol=0, atol=1e-12)


@pytest.mark.parametrize("method", ["5555", "bspl5j"])
def test_a_millisecond_beside_a_quarter_hour_is_refused(method):
    # returned before with position jumps of 1e-5..1.5e-4 of the joint's range
    rng = np.random.default_rng(3)
    durations = 10.0 ** rng.uniform(-3, 3, 199)
    durations[:2] = [1e-3, 1e3]
    with pytest.raises(PlanningError, match="^durations: too uneven"):
        interpolate(rng.normal(size=(200, 3)), durations, method)


@pytest.mark.parametrize("field, kwargs", [
    ("positions", {"positions": [[0.0], [1e308], [2.0], [3.0]]}),
    ("start.velocity", {"start": BoundaryState(velocity=1e308)}),
    ("end.jerk", {"end": BoundaryState(jerk=-1e308)}),
])
def test_an_input_too_large_for_floating_point_is_named(field, kwargs):
    arguments = {"positions": [[0.0], [1.0], [2.0], [3.0]], "durations": [1.0, 1.0, 1.0],
                 **kwargs}
    with pytest.raises(PlanningError, match=f"^{field}: "):
        interpolate(**arguments)


@pytest.mark.parametrize("method", ["5455", "5555"])
def test_ten_thousand_via_points(method):
    rng = np.random.default_rng(4)
    positions = np.cumsum(rng.normal(size=(10_000, 2)), axis=0)
    trajectory = interpolate(positions, rng.uniform(0.5, 2.0, 9_999), method)
    assert np.allclose(trajectory.evaluate(trajectory.breakpoints), positions,
                       rtol=0, atol=1e-8 * np.abs(positions).max())
    assert np.all(np.isfinite(trajectory.peaks().as_array()))
    # velocity continuity at every via point, seen from both sides
    eps = 1e-9
    inner = trajectory.breakpoints[1:-1]
    left = trajectory.evaluate(inner - eps, 1)
    right = trajectory.evaluate(inner + eps, 1)
    scale = np.abs(left).max()
    assert np.abs(left - right).max() < 1e-6 * scale
