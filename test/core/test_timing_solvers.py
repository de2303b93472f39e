"""The optimizer's parts beside SLSQP: the compressed banded Jacobian against the exact
adjoint one, the sparse SLP against SLSQP, progress and abandonment, the memory bound,
given timings within round-off, and trivial plans within tiny limits."""

import numpy as np
import pytest
from numpy.polynomial.polynomial import polyval
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from random_paths import straight_line_path
from traj5455_ros.core import (BoundaryState, Limits, PlanningAbandoned, PlanningError,
                               peak_ratios, plan_min_time)
from traj5455_ros.core.costs import make_cost
from traj5455_ros.core.methods import METHODS
from traj5455_ros.core.peaks import derivative_polynomial
from traj5455_ros.core.timing import (TimingPoint, TimingProblem, optimize_timing, slp, slsqp,
                                     subsampled)
from traj5455_ros.core.timing.banded import _colours, banded_ratio_jacobian
from traj5455_ros.core.timing.feasibility import feasible_results
from traj5455_ros.core.timing.planner import (PLANNING_MEMORY_BOUND, _plan_subsample,
                                              dense_jacobian_bytes)
from traj5455_ros.core.timing.slp import DECAYING_METHODS, solve_slp
from traj5455_ros.core.timing.slsqp import solve_slsqp
from traj5455_ros.core.timing.starts import chord_timing
from traj5455_ros.core.timing.subsampled import (COARSE_SEGMENTS, densely_sampled,
                                                  subsampled_start,
                                                  turns_gently)

PAPER = Limits(velocity=0.225, acceleration=2.4, jerk=2.4)


def random_walk(rng, num_points, num_joints):
    """The issue's long path: steps N(0, 0.05) rad, v 2-3, a 8-12, j 40-60."""
    points = np.cumsum(rng.normal(0, 0.05, (num_points, num_joints)), axis=0)
    limits = Limits(rng.uniform(2, 3, num_joints), rng.uniform(8, 12, num_joints),
                    rng.uniform(40, 60, num_joints))
    return points, limits


def problem_of(method, points, limits):
    rest = np.zeros((3, points.shape[1]))
    return TimingProblem(METHODS[method], points, limits.per_joint(points.shape[1]), rest,
                         rest, make_cost("time", {}))


@given(segments=st.lists(st.integers(0, 200), min_size=1, max_size=300),
       spacing=st.integers(1, 60))
def test_colours_keep_members_apart_with_the_fewest_colours(segments, spacing):
    segment = np.array(segments)
    colour, colours = _colours(segment, spacing)
    assert set(colour) == set(range(colours))
    for k in range(colours):
        members = np.sort(segment[colour == k])
        assert np.all(np.diff(members) >= spacing)
    # no fewer will do: the constraints within some `spacing` consecutive segments need
    # a colour each
    crowded = max(np.sum((segment >= s) & (segment < s + spacing)) for s in segment)
    assert colours == crowded


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), num_points=st.integers(3, 70),
       method=st.sampled_from(sorted(DECAYING_METHODS)))
def test_the_banded_jacobian_equals_the_exact_adjoint_one(seed, num_points, method):
    rng = np.random.default_rng(seed)
    points, limits = random_walk(rng, num_points, 2)
    problem = problem_of(method, points, limits)
    # an uneven timing: durations a factor 4 apart
    durations = chord_timing(points, problem.limits) * rng.uniform(0.5, 2, num_points - 1)
    point = TimingPoint(problem, durations)
    ids = np.arange(point.ratios.size)
    exact = problem.constraint_jacobian(point, ids)
    banded = banded_ratio_jacobian(point, ids, 20).toarray()       # 0.43^20 ≈ 5e-8
    np.testing.assert_allclose(banded, exact, rtol=0, atol=1e-6 * np.abs(exact).max())


def test_a_band_as_wide_as_the_path_is_exact_for_any_method():
    rng = np.random.default_rng(3)
    points, limits = random_walk(rng, 9, 3)
    for method in METHODS:
        problem = problem_of(method, points, limits)
        point = TimingPoint(problem, chord_timing(points, problem.limits))
        ids = np.arange(point.ratios.size)
        np.testing.assert_allclose(banded_ratio_jacobian(point, ids, 8).toarray(),
                                   problem.constraint_jacobian(point, ids), rtol=1e-12,
                                   atol=1e-12 * np.abs(point.ratios).max())


@pytest.mark.parametrize("method", sorted(DECAYING_METHODS))
def test_a_row_read_at_the_runner_up_is_the_derivative_of_that_extreme(method):
    """SLP's runner-up rows: the ratio of |derivative| at the runner-up's fixed location,
    differentiated by central differences of whole interpolations."""
    rng = np.random.default_rng(4)
    points, limits = random_walk(rng, 12, 2)
    problem = problem_of(method, points, limits)
    durations = chord_timing(points, problem.limits) * rng.uniform(0.7, 1.4, 11)
    point = TimingPoint(problem, durations)
    runner_up_ratios, runner_up_locations = point.runner_ups
    ids = np.flatnonzero(runner_up_ratios.ravel() > 0.1 * runner_up_ratios.max())
    order, piece, joint = np.unravel_index(ids, point.ratios.shape)
    locations = runner_up_locations.ravel()[ids]

    def ratios_at_locations(z):
        other = TimingPoint(problem, np.exp(z))
        values = [polyval(s, derivative_polynomial(other.coefficients[p, :, j], m + 1))
                  for s, m, p, j in zip(locations, order, piece, joint)]
        return (np.abs(values) / other.piece_durations[piece] ** (order + 1)
                / problem.limits[order, joint])

    z = np.log(durations)
    assert np.allclose(ratios_at_locations(z), runner_up_ratios.ravel()[ids], rtol=1e-12)
    step = 1e-6
    numeric = np.stack([(ratios_at_locations(z + step * unit)
                         - ratios_at_locations(z - step * unit)) / (2 * step)
                        for unit in np.eye(len(z))], axis=1)
    rows = banded_ratio_jacobian(point, ids, problem.num_segments, locations,
                                 runner_up_ratios.ravel()[ids]).toarray()
    np.testing.assert_allclose(rows, numeric, rtol=0, atol=1e-6 * np.abs(numeric).max())


@settings(max_examples=10, deadline=None)
@example(seed=227, num_points=3, num_joints=1, method="434")
@given(seed=st.integers(0, 2**32 - 1), num_points=st.integers(2, 20),
       num_joints=st.integers(1, 3), method=st.sampled_from(sorted(DECAYING_METHODS)))
def test_slp_plans_within_the_limits_near_slsqp(seed, num_points, num_joints, method):
    rng = np.random.default_rng(seed)
    points = rng.uniform(-0.2, 0.2, (num_points, num_joints))
    problem = problem_of(method, points, PAPER)
    runs = {}
    for solver in (solve_slp, solve_slsqp):
        point, iterations, _ = optimize_timing(problem, solver=solver)
        runs[solver] = point
        assert point.max_ratio <= 1 + 1e-12        # the exact peaks, not the band
        assert point.max_ratio >= 1 - 1e-6         # a limit binds
    # Near the full optimizer's optimum, or at a local optimum of its own. On short random
    # paths (where the planner never uses SLP: it starts at SLP_FROM_SEGMENTS) SLP can
    # settle in a neighbouring local optimum, which SLSQP started there cannot improve:
    # seen in 2 draws of 400, up to 11 % above SLSQP's (434, one joint, seeds 227 and
    # 1928309970). On the long paths it plans, bench_scale.py measures it within 5.1e-4.
    slp_optimum, slsqp_optimum = runs[solve_slp], runs[solve_slsqp]
    if slp_optimum.objective > slsqp_optimum.objective * 1.01:
        polished = solve_slsqp(problem, slp_optimum)
        assert polished.converged
        assert all(point.objective >= slp_optimum.objective * (1 - 1e-6)
                   for point in feasible_results(polished))


@pytest.mark.parametrize("scale", [1.05, 0.95], ids=["inside", "outside"])
def test_the_lp_without_rows_that_cannot_bind_steps_as_with_every_row(scale):
    """SLP leaves out of its LP the rows no step inside the box can bring to their bound;
    the LP with every row, built here, must predict the same decrease, and the step must
    keep every row (inside the limits) or its excess no larger (outside)."""
    points, limits = random_walk(np.random.default_rng(5), 40, 3)
    problem = problem_of("5555", points, limits)
    point = TimingPoint(problem, optimize_timing(problem, solver=solve_slp)[0].durations
                        * scale * np.random.default_rng(6).uniform(0.98, 1.02, 39))
    ids = np.arange(point.ratios.size)
    rivals = np.flatnonzero(point.runner_ups[0].ravel() > 0)
    box = np.full(problem.num_segments, 0.05)
    step, predicted = slp._lp_step(point, ids, rivals, 12, box, point.objective)
    assert step.shape == box.shape and np.all(np.abs(step) <= box * (1 + 1e-9))

    rows = np.concatenate([ids, rivals])
    ratios = np.concatenate([point.ratios.ravel(), point.runner_ups[0].ravel()[rivals]])
    locations = np.concatenate([point.locations.ravel(),
                                point.runner_ups[1].ravel()[rivals]])
    jacobian = banded_ratio_jacobian(point, rows, 12, locations, ratios).toarray()
    count = len(rows)
    gradient = point.durations / point.objective
    excess = np.maximum(point.ratios - 1, 0).sum()
    # every row, each with its slack: ratio + J d - s <= 1, s >= 0 at the penalty
    full = linprog(np.concatenate([gradient, np.full(count, slp._PENALTY)]),
                   A_ub=np.hstack([jacobian, -np.eye(count)]), b_ub=1 - ratios,
                   bounds=[(-b, b) for b in box] + [(0, None)] * count, method="highs")
    assert full.status == 0
    assert predicted == pytest.approx(slp._PENALTY * excess - full.fun, rel=1e-8, abs=1e-12)
    linearized = ratios + jacobian @ step
    if scale > 1:
        assert excess == 0 and linearized.max() <= 1 + 1e-9
    else:
        assert excess > 0 and np.maximum(linearized - 1, 0).sum() <= excess


def test_slp_steps_past_a_peak_that_passes_between_two_extremes():
    # bench_scale's 151-point walk, seed 1: the jerk of piece 148 is as large at its end
    # as inside it. Linearized at the peak's extreme alone, every step there was rejected
    # and SLP stopped 1.26e-3 above SLSQP; with the runner-up's rows 4e-4
    points, limits = random_walk(np.random.default_rng(1), 151, 6)
    problem = problem_of("5555", points, limits)
    slp_optimum, _, _ = optimize_timing(problem, solver=solve_slp)
    slsqp_optimum, _, _ = optimize_timing(problem, solver=solve_slsqp)
    assert slp_optimum.feasible and slp_optimum.objective <= slsqp_optimum.objective * (1 + 8e-4)


def test_long_paths_plan_with_slp_in_memory_linear_in_n():
    rng = np.random.default_rng(0)
    points, limits = random_walk(rng, 320, 1)
    plan = plan_min_time(points, limits, "5555")
    assert np.all(peak_ratios(plan.trajectory, limits) <= 1 + 1e-9)
    assert peak_ratios(plan.trajectory, limits).max() >= 1 - 1e-6
    # the dense alternative would need N² memory: 5455 at 10^5 points is refused up front
    huge = problem_of("5455", np.zeros((100_000, 6)), Limits(2.5, 10, 50))
    assert dense_jacobian_bytes(huge) > PLANNING_MEMORY_BOUND


def test_a_plan_too_big_for_memory_is_refused_up_front_naming_the_field():
    points = np.cumsum(np.random.default_rng(1).normal(0, 0.05, (20_000, 6)), axis=0)
    with pytest.raises(PlanningError, match=r"^positions: 20000 via points need about .* GiB"):
        plan_min_time(points, Limits(2.5, 10, 50), "5455")


def test_progress_reports_every_iteration_and_can_abandon():
    points = np.random.default_rng(2).uniform(-0.2, 0.2, (8, 3))
    seen = []
    plan = plan_min_time(points, PAPER, progress=seen.append)
    assert [p.iteration for p in seen] == list(range(1, len(seen) + 1))
    assert len(seen) >= plan.iterations >= 1
    # SLSQP's last iterate may be a hair outside; the plan is then moved inside
    assert seen[-1].violation <= 1e-6 and seen[-1].elapsed > 0
    with pytest.raises(PlanningAbandoned, match=r"^progress: the caller abandoned the plan "
                                                r"after 3 iterations"):
        plan_min_time(points, PAPER, progress=lambda p: p.iteration >= 3)
    with pytest.raises(PlanningAbandoned, match=r"^max_compute_time: planning took longer "
                                                r"than 1e-06 s"):
        plan_min_time(points, PAPER, max_compute_time=1e-6)
    with pytest.raises(PlanningError, match=r"^max_compute_time: must be a positive"):
        plan_min_time(points, PAPER, max_compute_time=0.0)


@pytest.mark.parametrize("excess", [8e-12, 4e-11, 5e-10])
@pytest.mark.parametrize("moving", [False, True], ids=["rest", "moving"])
def test_a_given_timing_outside_by_round_off_is_moved_onto_the_limits(excess, moving):
    points = np.array([[0.0, 0.0], [0.1, 0.05], [-0.05, 0.1], [0.08, 0.0], [0.0, 0.0]])
    start = BoundaryState(velocity=[0.02, -0.01]) if moving else BoundaryState()
    plain = plan_min_time(points, PAPER, start=start)
    # the optimum squeezed so that its tightest peak exceeds the limit by ~excess
    squeezed = plain.durations * (1 - excess / 3)
    warm = plan_min_time(points, PAPER, start=start, initial_durations=squeezed)
    assert peak_ratios(warm.trajectory, PAPER).max() <= 1 + 1e-12
    assert warm.duration <= squeezed.sum() * (1 + 1e-8)


def test_a_trivial_plan_stays_within_a_tiny_jerk_limit():
    # (the problem report: 5 identical points, jerk limit 3.2e-9, reported ratio 1.083)
    limits = Limits(1e-3, 1e-3, 3.2e-9)
    for method in METHODS:
        plan = plan_min_time([[0.3, -0.7, 1.1]] * 5, limits, method)
        assert plan.status == "trivial"
        assert peak_ratios(plan.trajectory, limits).max() <= 1 + 1e-12


CORNERS = [[0.0, 0.0, 0.0], [0.4, 0.1, -0.2], [0.5, 0.6, 0.1], [0.1, 0.9, 0.3], [-0.2, 1.0, 0.0]]


def test_only_paths_that_turn_gently_count_as_densely_sampled():
    line = problem_of("5555", straight_line_path(3 * COARSE_SEGMENTS, CORNERS), PAPER)
    walk = problem_of("5555", random_walk(np.random.default_rng(0), 3 * COARSE_SEGMENTS, 3)[0],
                      PAPER)
    short = problem_of("5555", straight_line_path(COARSE_SEGMENTS, CORNERS), PAPER)
    assert densely_sampled(line)
    assert not densely_sampled(walk)
    assert not densely_sampled(short)       # SLSQP plans those from the chord start
    assert turns_gently(short) and not turns_gently(walk)   # SLSQP's share of slots


def test_a_path_sampled_more_densely_plans_about_as_fast():
    # The same straight lines at 100 and at 160 via points (SLSQP plans the first, SLP the
    # second): the denser one passes more points, so it takes a little longer (21 %).
    # From the chord start alone SLP planned it 95 % longer: its steps could not follow
    # the thin set of feasible timings the dense points leave (see subsampled.py).
    coarse = plan_min_time(straight_line_path(100, CORNERS), PAPER, "5555")
    dense = plan_min_time(straight_line_path(160, CORNERS), PAPER, "5555")
    assert peak_ratios(dense.trajectory, PAPER).max() <= 1 + 1e-9
    assert dense.duration < 1.3 * coarse.duration


def test_one_more_via_point_does_not_make_a_dense_path_much_slower():
    # SLSQP plans 149 segments, SLP 150: alone, SLP planned the 151-point line 12 % longer
    # than SLSQP the 150-point one; SLSQP from the chord start runs beside it there
    shorter = plan_min_time(straight_line_path(150, CORNERS), PAPER, "5555")
    longer = plan_min_time(straight_line_path(151, CORNERS), PAPER, "5555")
    assert peak_ratios(longer.trajectory, PAPER).max() <= 1 + 1e-9
    assert longer.duration <= 1.01 * shorter.duration


def test_the_start_of_a_dense_path_slows_down_only_where_it_exceeds_the_limits(monkeypatch):
    # Read off the plan of a subsample, the whole path passes its sharper corners too fast;
    # scaled uniformly onto the limits the start took 1.6x as long (1.9-2x at 200-400
    # points): the time of every other segment was lost to the corners.
    problem = problem_of("5555", straight_line_path(160, CORNERS), PAPER)
    slowed = subsampled_start(problem, _plan_subsample)
    monkeypatch.setattr(subsampled, "_SLOWING_ROUNDS", 0)
    uniform = subsampled_start(problem, _plan_subsample)
    assert slowed.feasible and slowed.max_ratio >= 1 - 1e-9     # on its tightest limit
    assert uniform.feasible
    assert slowed.objective < 0.7 * uniform.objective


# two lines through 5 joints, sampled as a Cartesian path arrives from MoveIt
GENTLE_CORNERS = [[-0.14, -0.08, -0.08, -0.05, -0.11], [-0.14, -0.02, -0.13, 0.08, 0.0],
                  [-0.2, -0.16, -0.05, 0.0, -0.05]]


def test_a_long_sampled_path_plans_faster_from_a_plan_of_every_third_point(monkeypatch):
    # 700 via points: the 80-segment subsample cuts each corner over 9 of them; planned
    # from every third via point as well (itself from its own subsamples), 0.91x the time
    points = straight_line_path(700, GENTLE_CORNERS)
    refined = plan_min_time(points, PAPER, "5555")
    monkeypatch.setattr(subsampled, "_REFINED_STRIDE", len(points))
    coarse_only = plan_min_time(points, PAPER, "5555")
    assert peak_ratios(refined.trajectory, PAPER).max() <= 1 + 1e-9
    assert refined.duration < 0.95 * coarse_only.duration


def test_a_short_sampled_path_plans_as_fast_as_with_every_constraint_in_view(monkeypatch):
    # With random walks' 1.5 slots per variable SLSQP stopped 14 % above the plan that
    # sees every peak constraint: near their limits, the ratios outnumbered the slots.
    points = straight_line_path(28, GENTLE_CORNERS)
    planned = plan_min_time(points, PAPER, "545")
    monkeypatch.setattr(slsqp, "_MIN_SLOTS", 10 ** 9)
    every = plan_min_time(points, PAPER, "545")
    assert peak_ratios(planned.trajectory, PAPER).max() <= 1 + 1e-9
    assert planned.duration <= (1 + 1e-3) * every.duration
