"""The paper's comparison methods against independent constructions.

- spl3j and bspl5j: scipy's ``make_interp_spline`` with an explicit knot vector — the via
  times plus one extra knot at the middle of the first and of the last segment (thirds of
  a lone segment), boundary multiplicity k + 1 — and the imposed end derivatives as
  ``bc_type``. That B-spline is the unique spline of the literature's definition.
- 434 and 445 (and 545) against the brute-force dense solve of dense_reference.py (raw
  monomial coefficients per segment, one dense row per condition, np.linalg.solve;
  written from the method document, not from the package), from the shortest sequence
  each method's own pattern allows — test_interpolation.py covers N ≥ 4 for all the
  polynomial methods.
- every method: the continuity it promises at every knot, and a step in the next
  derivative there (so the promise is exactly the advertised one, not more).
"""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from scipy.interpolate import make_interp_spline

from dense_reference import dense_solve, evaluate
from traj5455_ros.core import METHODS, BoundaryState, interpolate

BSPLINES = {"spl3j": 3, "bspl5j": 5}   # method -> spline degree

# Continuity order at interior via points and at free knots, from the literature:
# SPL3J is a cubic spline (C2), 434 is Ho & Cook's quartic-cubic-quartic (C2), 445
# Petrinec & Kovačič's jerk-continuous quartics (C3), BSPL5J a quintic spline (C4);
# 5455/545 are C3; 5555 is C4 except C3 at the first and last interior via points.
CONTINUITY = {
    "spl3j": lambda knots: [2] * knots,
    "434": lambda knots: [2] * knots,
    "445": lambda knots: [3] * knots,
    "545": lambda knots: [3] * knots,
    "5455": lambda knots: [3] * knots,
    "5555": lambda knots: [3] + [4] * (knots - 2) + [3],
    "bspl5j": lambda knots: [4] * knots,
}
# smallest N at which each method uses its own segment pattern (not the split layout)
OWN_PATTERN_FROM = {"spl3j": 2, "434": 3, "445": 2, "545": 3, "5455": 4, "5555": 4,
                    "bspl5j": 2}


def random_case(seed: int, num_points: int, num_joints: int, method: str):
    rng = np.random.default_rng(seed)
    positions = rng.normal(size=(num_points, num_joints))
    durations = rng.uniform(0.3, 3.0, num_points - 1)
    start, end = rng.normal(size=(3, num_joints)), rng.normal(size=(3, num_joints))
    start[METHODS[method].start_orders:] = 0.0
    end[METHODS[method].end_orders:] = 0.0
    return positions, durations, start, end


def expected_knots(durations: np.ndarray) -> np.ndarray:
    """Via times plus the extra knot at the middle of the first and last segments."""
    via = np.concatenate([[0.0], np.cumsum(durations)])
    if len(durations) == 1:
        return np.array([0.0, via[1] / 3, 2 * via[1] / 3, via[1]])
    first = 0.5 * (via[0] + via[1])
    last = 0.5 * (via[-2] + via[-1])
    return np.concatenate([[via[0], first], via[1:-1], [last, via[-1]]])


def one_sided(trajectory, order: int) -> tuple[np.ndarray, np.ndarray]:
    """order-th derivative at interior knots from the left and from the right, (P-1, J)."""
    ppoly = trajectory.as_ppoly()
    if order:
        ppoly = ppoly.derivative(order)
    c, widths = ppoly.c, np.diff(ppoly.x)
    degree = c.shape[0] - 1
    at_right_end = sum(c[k] * widths[:, None] ** (degree - k) for k in range(degree + 1))
    return at_right_end[:-1], c[-1][1:]


@given(seed=st.integers(0, 2**32 - 1), num_points=st.integers(2, 14),
       num_joints=st.integers(1, 4), method=st.sampled_from(sorted(BSPLINES)))
def test_bspline_methods_equal_scipy_interpolating_spline(seed, num_points, num_joints, method):
    degree = BSPLINES[method]
    positions, durations, start, end = random_case(seed, num_points, num_joints, method)
    trajectory = interpolate(positions, durations, method, BoundaryState(*start),
                             BoundaryState(*end))
    assert np.allclose(trajectory.knots, expected_knots(durations), rtol=0, atol=1e-12)
    knots = trajectory.knots    # the same to rounding; scipy wants its breakpoints inside

    orders = range(1, METHODS[method].start_orders + 1)
    reference = make_interp_spline(
        trajectory.breakpoints, positions, k=degree,
        t=np.concatenate([[knots[0]] * degree, knots, [knots[-1]] * degree]),
        bc_type=([(m, start[m - 1]) for m in orders], [(m, end[m - 1]) for m in orders]))
    rng = np.random.default_rng(seed + 1)
    times = np.concatenate([knots, rng.uniform(0, knots[-1], 60)])
    for order in range(degree + 1):
        # the top derivative is piecewise constant: compare it away from the knots only
        at = times[len(knots):] if order == degree else times
        expected = reference(at, nu=order)
        scale = max(1.0, np.abs(expected).max())
        assert np.abs(trajectory.evaluate(at, order) - expected).max() <= 1e-8 * scale, order


@given(seed=st.integers(0, 2**32 - 1), extra_points=st.integers(0, 10),
       num_joints=st.integers(1, 4), method=st.sampled_from(["434", "445", "545"]))
def test_polynomial_methods_agree_with_dense_monomial_solve(seed, extra_points, num_joints,
                                                            method):
    num_points = OWN_PATTERN_FROM[method] + extra_points
    positions, durations, start, end = random_case(seed, num_points, num_joints, method)
    trajectory = interpolate(positions, durations, method, BoundaryState(*start),
                             BoundaryState(*end))
    reference = dense_solve(method, positions, durations, start, end)
    times = np.concatenate([trajectory.breakpoints,
                            np.random.default_rng(seed).uniform(0, trajectory.duration, 40)])
    for order in range(4):
        expected = evaluate(reference, durations, times, order)
        scale = max(1.0, np.abs(expected).max())
        assert np.abs(trajectory.evaluate(times, order) - expected).max() <= 1e-9 * scale


@given(seed=st.integers(0, 2**32 - 1), extra_points=st.integers(0, 10),
       num_joints=st.integers(1, 3), method=st.sampled_from(sorted(CONTINUITY)))
def test_promised_continuity_holds_and_the_next_derivative_steps(
        seed, extra_points, num_joints, method):
    num_points = OWN_PATTERN_FROM[method] + extra_points
    positions, durations, start, end = random_case(seed, num_points, num_joints, method)
    trajectory = interpolate(positions, durations, method, BoundaryState(*start),
                             BoundaryState(*end))
    promised = np.array(CONTINUITY[method](len(trajectory.knots) - 2), dtype=int)
    if promised.size == 0:
        return
    for order in range(0, int(promised.max()) + 2):
        left, right = one_sided(trajectory, order)
        scale = max(1.0, np.abs(left).max(), np.abs(right).max())
        step = np.abs(right - left).max(axis=1) / scale        # (knots,)
        continuous = order <= promised
        assert np.all(step[continuous] <= 1e-8), f"derivative {order} steps where promised"
        # generic data: a derivative the method does not promise really does step
        stepping = order == promised + 1
        assert np.all(step[stepping] > 1e-7), f"derivative {order} unexpectedly continuous"
