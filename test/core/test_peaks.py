"""Exact peaks: never below any sample, and equal to an independent bounded maximization."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

from traj5455_ros.core import METHODS, BoundaryState, interpolate


def random_trajectory(seed, num_points, num_joints, method):
    rng = np.random.default_rng(seed)
    spec = METHODS[method]
    start = rng.normal(size=3)
    end = rng.normal(size=3)
    start[spec.start_orders:] = end[spec.end_orders:] = 0.0
    return interpolate(rng.normal(size=(num_points, num_joints)),
                       rng.uniform(0.2, 2.0, num_points - 1), method,
                       BoundaryState(*start), BoundaryState(*end))


def refined_maximum(trajectory, order, joint):
    """Max |d^order q_joint| by dense sampling, then bounded scalar search, per piece.

    Each piece is evaluated as its own polynomial on its closed interval, so the
    one-sided limits at knots where this derivative jumps are included.
    """
    ppoly = trajectory.as_ppoly()
    best = 0.0
    for piece, width in enumerate(np.diff(trajectory.knots)):
        polynomial = np.poly1d(ppoly.c[:, piece, joint]).deriv(order)
        grid = np.linspace(0.0, width, 64)
        values = np.abs(polynomial(grid))
        best = max(best, values.max())
        # refine every local maximum of the grid: two near-equal humps are common
        padded = np.concatenate([[-np.inf], values, [-np.inf]])
        humps = np.flatnonzero((values >= padded[:-2]) & (values >= padded[2:]))
        for k in humps:
            found = minimize_scalar(lambda tau: -abs(polynomial(tau)),
                                    bounds=(grid[max(k - 1, 0)], grid[min(k + 1, 63)]),
                                    method="bounded",
                                    options={"xatol": 1e-13 * max(1.0, width)})
            best = max(best, -found.fun)
    return best


@given(seed=st.integers(0, 2**32 - 1), num_points=st.integers(2, 12),
       num_joints=st.integers(1, 3), method=st.sampled_from(sorted(METHODS)))
def test_peaks_match_a_refined_search_and_bound_every_sample(seed, num_points, num_joints,
                                                               method):
    trajectory = random_trajectory(seed, num_points, num_joints, method)
    peaks = trajectory.peaks().as_array()
    samples = np.linspace(0, trajectory.duration, 4001)
    for order in (1, 2, 3):
        sampled = np.abs(trajectory.evaluate(samples, order)).max(axis=0)
        assert np.all(peaks[order - 1] >= sampled * (1 - 1e-12)), order
        for joint in range(num_joints):
            reference = refined_maximum(trajectory, order, joint)
            assert abs(peaks[order - 1, joint] - reference) <= 1e-9 * max(reference, 1e-12)


def test_peak_at_a_double_root_and_on_constant_pieces():
    # Zero motion: every derivative is identically zero, peaks are exactly zero, also
    # away from the origin and in millisecond pieces (where rounding noise of 1e-17 in
    # the coefficients was a jerk of 1e-8)
    for method in METHODS:
        still = interpolate(np.full((5, 2), 0.3), np.full(4, 1e-3), method)
        assert np.all(still.peaks().as_array() == 0.0), method
    # A symmetric rest-to-rest move: the velocity peak is at the middle of the motion.
    move = interpolate([0.0, 1.0], [2.0], "5455")
    t = np.linspace(0, 2, 200001)
    assert np.isclose(move.peaks().velocity[0], np.abs(move.evaluate(t, 1)).max(), rtol=1e-9)
