"""trajectory_metrics(): hand-computed polynomials, Gauss–Legendre quadrature, the paper's
jerk-step counts."""

import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.polynomial import Polynomial

from traj5455_ros.core import (METHODS, BoundaryState, PlanningError, interpolate,
                               trajectory_metrics)
from traj5455_ros.core.metrics import derivative_steps, knot_jumps


def test_rest_to_rest_quintic_matches_closed_forms():
    # 445 on two via points is the one quintic with zero velocity and acceleration at both
    # ends: q = q0 + D (10 s³ - 15 s⁴ + 6 s⁵), s = t / T. By hand:
    # ∫q̈² dt = 120/7 D²/T³, ∫q⃛² dt = 720 D²/T⁵, peaks 15/8 D/T, 10/√3 D/T², 60 D/T³,
    # and jerk 60 D/T³ at both ends (a step from and to rest).
    start, displacement, duration = np.array([0.1, -0.2]), np.array([0.3, -0.4]), 2.5
    trajectory = interpolate([start, start + displacement], [duration], "445")
    metrics = trajectory_metrics(trajectory)
    squared = displacement @ displacement
    assert metrics.duration == duration
    assert metrics.acceleration_integral == pytest.approx(120 / 7 * squared / duration**3)
    assert metrics.jerk_integral == pytest.approx(720 * squared / duration**5)
    assert metrics.rms_acceleration == pytest.approx(np.sqrt(120 / 7 * squared) / duration**2)
    assert metrics.rms_jerk == pytest.approx(np.sqrt(720 * squared) / duration**3)
    distance = np.abs(displacement)
    assert np.allclose(metrics.peaks.velocity, 15 / 8 * distance / duration)
    assert np.allclose(metrics.peaks.acceleration, 10 / np.sqrt(3) * distance / duration**2)
    assert np.allclose(metrics.peaks.jerk, 60 * distance / duration**3)
    end_step = 60 * distance.max() / duration**3
    assert np.allclose(metrics.jerk_steps, [end_step, end_step])
    assert metrics.jerk_discontinuities == 2
    assert metrics.end_jerk == pytest.approx(end_step)
    assert metrics.max_jerk_step == pytest.approx(end_step)
    assert metrics.peak_jerk == pytest.approx(end_step)


def test_quartics_reproduced_by_5455_have_their_own_integrals_and_only_end_steps():
    # A quartic meets every condition of 5455 when the ends take its own derivatives, so
    # the trajectory is the quartic itself; integrals then follow from numpy's Polynomial.
    quartics = [Polynomial([0.3, -1.0, 0.5, 0.8, -0.2]),
                Polynomial([-0.1, 0.4, -0.6, 0.1, 0.05])]
    durations = np.array([0.4, 1.1, 0.7, 0.9, 1.3])
    times = np.concatenate([[0.0], np.cumsum(durations)])
    total = times[-1]

    def state(t):
        return BoundaryState(*(np.array([p.deriv(m)(t) for p in quartics]) for m in (1, 2, 3)))

    positions = np.column_stack([p(times) for p in quartics])
    metrics = trajectory_metrics(interpolate(positions, durations, "5455", state(0.0),
                                             state(total)))

    def integral(order):
        squared = sum(p.deriv(order) ** 2 for p in quartics).integ()
        return squared(total) - squared(0.0)
    assert metrics.acceleration_integral == pytest.approx(integral(2), rel=1e-10)
    assert metrics.jerk_integral == pytest.approx(integral(3), rel=1e-10)
    end_jerks = [max(abs(p.deriv(3)(t)) for p in quartics) for t in (0.0, total)]
    assert metrics.jerk_discontinuities == 2       # the ends; C3 everywhere inside
    assert metrics.end_jerk == pytest.approx(max(end_jerks))
    assert np.allclose(metrics.jerk_steps[[0, -1]], end_jerks)
    assert np.all(metrics.jerk_steps[1:-1] <= 1e-9)


def random_trajectory(seed, num_points, num_joints, method):
    rng = np.random.default_rng(seed)
    spec = METHODS[method]
    start, end = rng.normal(size=(3, num_joints)), rng.normal(size=(3, num_joints))
    start[spec.start_orders:] = 0.0
    end[spec.end_orders:] = 0.0
    return interpolate(rng.normal(size=(num_points, num_joints)),
                       rng.uniform(0.2, 2.0, num_points - 1), method,
                       BoundaryState(*start), BoundaryState(*end))


@given(seed=st.integers(0, 2**32 - 1), num_points=st.integers(2, 12),
       num_joints=st.integers(1, 4), method=st.sampled_from(sorted(METHODS)))
def test_integrals_and_steps_agree_with_quadrature_and_one_sided_values(
        seed, num_points, num_joints, method):
    trajectory = random_trajectory(seed, num_points, num_joints, method)
    metrics = trajectory_metrics(trajectory)
    # Gauss–Legendre with 6 nodes per piece integrates degree ≤ 11 exactly (‖q̈‖² is ≤ 6)
    nodes, weights = np.polynomial.legendre.leggauss(6)
    knots = trajectory.knots
    middle, half = 0.5 * (knots[1:] + knots[:-1]), 0.5 * np.diff(knots)
    times = (middle[:, None] + half[:, None] * nodes).ravel()
    weight = (half[:, None] * weights).ravel()
    for order, value in ((2, metrics.acceleration_integral), (3, metrics.jerk_integral)):
        expected = weight @ np.sum(trajectory.evaluate(times, order) ** 2, axis=1)
        assert value == pytest.approx(expected, rel=1e-9, abs=1e-12)
    # one-sided jerk at the knots from the scipy PPoly: the left piece evaluated at its end
    ppoly = trajectory.as_ppoly().derivative(3)
    widths = np.diff(knots)
    left = np.array([np.polyval(ppoly.c[:, p, :], widths[p]) for p in range(len(widths))])
    right = ppoly.c[-1]
    steps = np.concatenate([right[:1], right[1:] - left[:-1], -left[-1:]])
    scale = max(1.0, np.abs(steps).max())
    assert np.allclose(derivative_steps(trajectory, 3), steps, rtol=0, atol=1e-9 * scale)
    assert np.allclose(knot_jumps(trajectory, 3), steps[1:-1], rtol=0, atol=1e-9 * scale)
    assert np.allclose(metrics.jerk_steps, np.abs(steps).max(axis=1), rtol=0,
                       atol=1e-9 * scale)
    assert metrics.peak_jerk == pytest.approx(trajectory.peaks().jerk.max())
    assert metrics.rms_acceleration == pytest.approx(
        np.sqrt(metrics.acceleration_integral / trajectory.duration))


# The paper (experimental section): "the SPL3J methods produces ... 10 points with
# discontinuous jerk. The application of the 434 and the 445 algorithms results in
# trajectories with 8 and 2 jerk discontinuities", 5455 and BSPL5J have none and null
# initial and final jerk; 8 via points from rest to rest.
@pytest.mark.parametrize("method, steps", [
    ("spl3j", 10), ("434", 8), ("445", 2), ("5455", 0), ("bspl5j", 0), ("545", 1), ("5555", 0),
])
def test_jerk_discontinuities_on_eight_via_points_are_the_papers(method, steps):
    rng = np.random.default_rng(5455)
    trajectory = interpolate(rng.normal(size=(8, 3)), rng.uniform(0.4, 1.2, 7), method)
    metrics = trajectory_metrics(trajectory)
    assert metrics.jerk_discontinuities == steps
    rests = metrics.end_jerk <= 1e-9 * metrics.peak_jerk
    assert rests == (method in ("5455", "bspl5j", "5555"))


def test_as_dict_is_plain_json():
    metrics = trajectory_metrics(random_trajectory(1, 6, 3, "5455"))
    document = json.loads(json.dumps(metrics.as_dict()))
    assert document["method"] == "5455"
    assert document["jerk_discontinuities"] == metrics.jerk_discontinuities
    assert document["peaks"]["jerk"] == pytest.approx(metrics.peaks.jerk.tolist())


@pytest.mark.parametrize("function, order", [
    (derivative_steps, 0), (derivative_steps, 6), (knot_jumps, -1), (knot_jumps, 6),
    (knot_jumps, 1.5),
])
def test_order_out_of_range_is_refused_naming_order(function, order):
    trajectory = random_trajectory(2, 4, 1, "5455")
    with pytest.raises(PlanningError, match="order"):
        function(trajectory, order)
