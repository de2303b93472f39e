"""interpolate(): agreement with a dense reference, exact interpolation, continuity."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from dense_reference import PATTERNS, dense_solve, evaluate
from traj5455_ros.core import METHODS, BoundaryState, interpolate

JERK_CONTINUOUS = ("5455", "545", "5555", "445", "bspl5j")


def random_case(seed, num_points, num_joints, method):
    rng = np.random.default_rng(seed)
    positions = rng.normal(size=(num_points, num_joints))
    durations = rng.uniform(0.3, 3.0, num_points - 1)
    start = rng.normal(size=(3, num_joints))
    end = rng.normal(size=(3, num_joints))
    spec = METHODS[method]
    start[spec.start_orders:] = 0.0     # what the method cannot impose must be left at rest
    end[spec.end_orders:] = 0.0
    return positions, durations, start, end


def piece_ends(trajectory, order):
    """Each piece's order-th derivative at its right end and at its left end, (P, J)."""
    derivative = trajectory.as_ppoly().derivative(order) if order else trajectory.as_ppoly()
    c, widths = derivative.c, np.diff(trajectory.knots)
    degree = c.shape[0] - 1
    ends = sum(c[k] * widths[:, None] ** (degree - k) for k in range(degree + 1))
    return ends, c[-1]


def states(start, end):
    return BoundaryState(*start), BoundaryState(*end)


@given(seed=st.integers(0, 2**32 - 1), num_points=st.integers(4, 60),
       num_joints=st.integers(1, 6), method=st.sampled_from(sorted(PATTERNS)))
def test_agrees_with_dense_monomial_solve(seed, num_points, num_joints, method):
    positions, durations, start, end = random_case(seed, num_points, num_joints, method)
    trajectory = interpolate(positions, durations, method, *states(start, end))
    reference = dense_solve(method, positions, durations, start, end)
    rng = np.random.default_rng(seed + 1)
    times = np.concatenate([trajectory.breakpoints, rng.uniform(0, trajectory.duration, 50)])
    for order in range(4):
        expected = evaluate(reference, durations, times, order)
        got = trajectory.evaluate(times, order)
        scale = np.abs(expected).max()
        assert np.abs(got - expected).max() <= 1e-9 * scale, f"derivative {order}"


@pytest.mark.parametrize("method", ["5455", "545", "5555"])
def test_a_single_quartic_is_reproduced_exactly(method):
    # A quartic satisfies every condition of these methods, and the solution is unique.
    quartic = np.polynomial.Polynomial([0.3, -1.0, 0.5, 0.8, -0.2])
    durations = np.array([0.4, 1.1, 0.7, 0.9, 1.3, 0.5])
    times = np.concatenate([[0.0], np.cumsum(durations)])
    derivative = [quartic.deriv(m) for m in range(1, 4)]
    start = BoundaryState(*(d(times[0]) for d in derivative))
    end = BoundaryState(*(d(times[-1]) for d in derivative))
    if method == "545":
        end = BoundaryState(end.velocity, end.acceleration)
    trajectory = interpolate(quartic(times), durations, method, start, end)
    samples = np.linspace(0, times[-1], 301)
    for order in range(5):
        expected = quartic.deriv(order)(samples) if order else quartic(samples)
        assert np.allclose(trajectory.evaluate(samples, order)[:, 0], expected,
                           rtol=0, atol=1e-11)


@given(seed=st.integers(0, 2**32 - 1), num_points=st.integers(2, 30),
       num_joints=st.integers(1, 4), method=st.sampled_from(JERK_CONTINUOUS))
def test_passes_through_points_with_c3_continuity_and_boundary_state(
        seed, num_points, num_joints, method):
    positions, durations, start, end = random_case(seed, num_points, num_joints, method)
    trajectory = interpolate(positions, durations, method, *states(start, end))
    assert np.allclose(trajectory.evaluate(trajectory.breakpoints), positions,
                       rtol=0, atol=1e-10)
    for order in range(4):
        ends, starts = piece_ends(trajectory, order)
        scale = max(1.0, np.abs(starts).max())
        assert np.abs(ends[:-1] - starts[1:]).max(initial=0) <= 1e-8 * scale, order
    for order in range(1, 4):
        if order <= trajectory.layout.start_orders:
            assert np.allclose(trajectory.evaluate(0.0, order), start[order - 1], atol=1e-9)
        if order <= trajectory.layout.end_orders:
            assert np.allclose(trajectory.evaluate(trajectory.duration, order),
                               end[order - 1], atol=1e-9)


def test_called_like_a_ppoly_and_shown_by_what_it_is():
    trajectory = interpolate([[0.0, 1.0], [0.5, 0.0], [1.0, 2.0]], [1.0, 1.5], "5555")
    reference = trajectory.as_ppoly()
    times = np.linspace(0.0, trajectory.duration, 7)
    for nu in range(4):
        assert np.allclose(trajectory(times, nu), reference(times, nu), rtol=1e-12, atol=1e-12)
    assert np.array_equal(trajectory(0.3), trajectory.evaluate(0.3, 0))
    assert repr(trajectory) == "Trajectory(method='5555', via_points=3, joints=2, duration=2.5 s)"
