"""plan_min_time: within the limits exactly, optimal against a slow independent search,
analytic gradients equal to finite differences, re-planning from a moving state no slower
than the motion it continues, negligible displacements as no motion, clear errors for
impossible requests."""

import warnings

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from scipy.integrate import quad
from scipy.optimize import minimize

from random_paths import straight_line_path
from traj5455_ros.core import (METHODS, BoundaryState, InfeasibleError, Limits, PlanningError,
                               interpolate, plan_min_time)
from traj5455_ros.core import assembly
from traj5455_ros.core.timing import feasibility, slsqp, starts
from traj5455_ros.core.assembly import System
from traj5455_ros.core.costs import make_cost
from traj5455_ros.core.timing import (FEASIBILITY_TOLERANCE, GIVEN_TIMING_TOLERANCE,
                                      TRIVIAL_SEGMENT_DURATION, TimingPoint, TimingProblem)

PAPER = Limits(velocity=0.225, acceleration=2.4, jerk=2.4)
# The guarantee: exact peaks within the limits to this relative precision.
WITHIN = 1 + 1e-9


def peak_ratios(trajectory, limits=PAPER):
    return trajectory.peaks().as_array() / limits.per_joint(trajectory.num_joints)


def boundary_arrays(rng, method, num_joints, size):
    """(3, J) start and end derivatives the method can impose, uniform in ±size."""
    spec = METHODS[method]
    start, end = rng.uniform(-size, size, (2, 3, num_joints))
    start[spec.start_orders:] = 0.0
    end[spec.end_orders:] = 0.0
    return start, end


def assert_valid_plan(plan, points, start=np.zeros(3), end=np.zeros(3), limits=PAPER):
    trajectory = plan.trajectory
    assert np.all(peak_ratios(trajectory, limits) <= WITHIN)
    np.testing.assert_allclose(trajectory.evaluate(trajectory.breakpoints), points,
                               atol=1e-9 * max(1.0, np.abs(points).max()))
    # the derivatives the method imposes at each end (434's end jerk is free)
    scale = np.maximum(np.abs([start, end]).max(), 1.0)
    for time, state, orders in ((0.0, start, trajectory.layout.start_orders),
                                (trajectory.duration, end, trajectory.layout.end_orders)):
        expected = np.broadcast_to(np.reshape(state, (3, -1)), (3, trajectory.num_joints))
        np.testing.assert_allclose(trajectory.kinematics(time)[1:1 + orders], expected[:orders],
                                   atol=1e-9 * scale)
    np.testing.assert_allclose(plan.durations, trajectory.durations)
    assert plan.duration == pytest.approx(plan.durations.sum(), rel=1e-12)


# --- the guarantee, for every method ---------------------------------------------------

@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), num_points=st.integers(2, 8),
       num_joints=st.integers(1, 3), method=st.sampled_from(sorted(METHODS)),
       moving_ends=st.booleans())
def test_plans_stay_within_the_limits_and_something_binds(seed, num_points, num_joints, method,
                                                          moving_ends):
    rng = np.random.default_rng(seed)
    points = rng.uniform(-0.3, 0.3, (num_points, num_joints))
    start, end = boundary_arrays(rng, method, num_joints, 0.02 if moving_ends else 0.0)
    try:
        plan = plan_min_time(points, PAPER, method, BoundaryState(*start), BoundaryState(*end))
    except InfeasibleError:
        # only an imposed moving state can make a timing impossible
        assert moving_ends
        return
    assert_valid_plan(plan, points, start, end)
    # minimum time: a limit binds somewhere, else every duration could shrink
    assert peak_ratios(plan.trajectory).max() >= 1 - 1e-6
    assert plan.status in ("optimal", "not_converged")
    assert plan.method == method and plan.cost == "time"
    assert plan.objective == pytest.approx(plan.duration)
    assert plan.iterations >= 1 and plan.compute_seconds > 0


# --- optimality against an independent, slow search -----------------------------------

def multistart_reference(points, method, start, end, rng, restarts=8):
    """Best Σh over random restarts of SLSQP on finite-difference gradients, with the
    constraints written from the public interpolate() + piece_peaks only."""
    limits = PAPER.per_joint(points.shape[1])
    states = BoundaryState(*start), BoundaryState(*end)

    def ratios(z):
        try:
            trajectory = interpolate(points, np.exp(z), method, *states)
        except PlanningError:       # a trial step too uneven to hold continuity
            pieces = METHODS[method].layout(len(z)).num_pieces
            return np.full(3 * pieces * points.shape[1], 1e6)
        return (trajectory.piece_peaks / limits[:, None, :]).ravel()

    best = np.inf
    for _ in range(restarts):
        z0 = np.log(rng.uniform(0.3, 10.0, len(points) - 1))
        found = minimize(lambda z: np.exp(z).sum(), z0, method="SLSQP",
                         constraints={"type": "ineq", "fun": lambda z: 1 - ratios(z)},
                         options={"maxiter": 400, "ftol": 1e-10})
        if ratios(found.x).max() <= WITHIN:
            best = min(best, float(np.exp(found.x).sum()))
    return best


@pytest.mark.parametrize("seed, num_points, num_joints, method, boundary", [
    (1, 4, 1, "5455", 0.0),
    (2, 5, 2, "5455", 0.0),
    (3, 6, 3, "5455", 0.0),
    (4, 5, 2, "5455", 0.03),
    (5, 6, 2, "5555", 0.0),
    (6, 5, 3, "545", 0.02),
    (7, 6, 1, "434", 0.03),
    (8, 4, 2, "bspl5j", 0.03),
    (9, 7, 2, "5555", 0.0),
    (10, 5, 3, "5555", 0.02),
    (11, 6, 2, "spl3j", 0.0),
])
def test_plan_is_as_fast_as_a_multistart_search(seed, num_points, num_joints, method, boundary):
    rng = np.random.default_rng(seed)
    points = rng.uniform(-0.3, 0.3, (num_points, num_joints))
    start, end = boundary_arrays(rng, method, num_joints, boundary)
    plan = plan_min_time(points, PAPER, method, BoundaryState(*start), BoundaryState(*end))
    reference = multistart_reference(points, method, start, end, rng)
    assert np.isfinite(reference)
    assert plan.duration <= reference * 1.005


# --- analytic gradients ----------------------------------------------------------------

def central_differences(function, z, step=1e-6):
    columns = []
    for k in range(len(z)):
        shift = np.zeros_like(z)
        shift[k] = step
        columns.append((function(z + shift) - function(z - shift)) / (2 * step))
    return np.stack(columns, axis=-1)


@pytest.mark.parametrize("method, cost, free_cycle_state", [
    (method, cost, False) for method in sorted(METHODS)
    for cost in ("time", "time_jerk", "time_energy")] + [
    # a free cycle state (start = end) needs a method imposing the jerk at both ends
    (method, "time", True) for method in ("5455", "5555", "bspl5j")])
def test_constraint_and_objective_gradients_match_finite_differences(method, cost,
                                                                      free_cycle_state):
    rng = np.random.default_rng(sorted(METHODS).index(method) + 10 * free_cycle_state)
    spec = METHODS[method]
    num_points, num_joints = 6, 2
    start, end = boundary_arrays(rng, method, num_joints, 0.3)
    problem = TimingProblem(spec, rng.uniform(-1, 1, (num_points, num_joints)),
                            PAPER.per_joint(num_joints), start, end, make_cost(cost, {}),
                            free_cycle_state=free_cycle_state)
    z = np.log(rng.uniform(0.5, 2.0, num_points - 1))
    if free_cycle_state:
        z = np.concatenate([z, rng.uniform(-0.5, 0.5, 3 * num_joints)])
    point = problem.point(z)
    everything = np.arange(problem.num_constraints)
    jacobian = problem.constraint_jacobian(point, everything)
    gradient = problem.objective_gradient(point, everything)
    numeric_jacobian = central_differences(lambda y: problem.point(y).ratios.ravel(), z)
    numeric_gradient = central_differences(lambda y: np.array(problem.point(y).objective), z)
    assert np.abs(jacobian - numeric_jacobian).max() <= 1e-6 * np.abs(numeric_jacobian).max()
    assert np.abs(gradient - numeric_gradient).max() <= 1e-6 * np.abs(numeric_gradient).max()
    # a subset of constraints gives the same rows
    subset = rng.choice(everything, 7, replace=False)
    np.testing.assert_allclose(problem.constraint_jacobian(problem.point(z), subset),
                               jacobian[subset], rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("method", sorted(METHODS))
@pytest.mark.parametrize("num_points", [2, 3, 7])
@pytest.mark.parametrize("one_row_per_block", [False, True])
def test_adjoint_gradients_match_finite_differences(method, num_points, one_row_per_block,
                                                    monkeypatch):
    if one_row_per_block:   # as on long paths, where the rows are contracted in blocks
        monkeypatch.setattr(assembly, "_BLOCK_ENTRIES", 1)
    rng = np.random.default_rng(num_points)
    spec = METHODS[method]
    start, end = boundary_arrays(rng, method, 2, 1.0)
    layout = spec.layout(num_points - 1)
    durations = rng.uniform(0.3, 2.0, num_points - 1)
    positions = rng.normal(size=(num_points, 2))
    cotangents = rng.normal(size=(5, layout.num_pieces, 6))
    joints = rng.integers(0, 2, 5)

    def functionals(h):
        coefficients = System(layout, h).solve(positions, start, end)   # (P, 6, J)
        return np.einsum("cpi,pic->c", cotangents, coefficients[..., joints])

    step = 1e-6
    expected = np.stack([(functionals(durations + step * e) - functionals(durations - step * e))
                         / (2 * step) for e in np.eye(len(durations))], axis=1)
    system = System(layout, durations)
    coefficients = system.solve(positions, start, end)
    np.testing.assert_allclose(
        system.duration_gradients(coefficients, start, end, cotangents, joints), expected,
        rtol=1e-6, atol=1e-7 * np.abs(expected).max())


# --- costs -----------------------------------------------------------------------------

@pytest.mark.parametrize("cost, option, order", [("time_jerk", "jerk_weight", 3),
                                                 ("time_energy", "energy_weight", 2)])
def test_integral_costs_trade_time_for_smoothness(cost, option, order):
    points = np.array([[0.0, 0.0], [0.05, 0.02], [0.1, -0.03], [0.02, 0.04], [0.0, 0.0]])
    fastest = plan_min_time(points, PAPER)
    smooth = plan_min_time(points, PAPER, cost=cost, time_weight=1.0, **{option: 10.0})
    assert_valid_plan(smooth, points)
    assert smooth.cost == cost

    def integral(plan):   # independent: adaptive quadrature of the PPoly derivative
        derivative = plan.trajectory.as_ppoly().derivative(order)
        knots = plan.trajectory.knots
        return sum(quad(lambda t: float(np.sum(derivative(t) ** 2)), a, b, epsabs=1e-13)[0]
                   for a, b in zip(knots[:-1], knots[1:]))

    assert smooth.duration > fastest.duration
    assert integral(smooth) < integral(fastest)
    assert smooth.objective == pytest.approx(smooth.duration + 10.0 * integral(smooth),
                                             rel=1e-8)


def test_a_heavier_jerk_weight_gives_a_slower_smoother_plan():
    points = np.array([0.0, 0.05, -0.02, 0.04])
    light = plan_min_time(points, PAPER, cost="time_jerk", jerk_weight=0.1)
    heavy = plan_min_time(points, PAPER, cost="time_jerk", jerk_weight=100.0)
    assert heavy.duration > light.duration
    assert heavy.trajectory.peaks().jerk[0] < light.trajectory.peaks().jerk[0]


# --- short sequences, repeated points, reversals, no motion ----------------------------

@pytest.mark.parametrize("points", [
    [[0.0, 0.0], [0.3, -0.1]],                                  # N = 2: split layout
    [[0.0, 0.0], [0.3, -0.1], [0.1, 0.2]],                      # N = 3: split layout
    [[0.0, 0.0], [0.2, 0.1], [0.2, 0.1], [0.4, 0.0]],           # a repeated via point
    [[0.0], [0.2], [0.2], [0.2], [0.0]],                        # three in a row, then back
    [[0.0], [0.3], [0.0], [0.3], [0.0]],                        # reversals
    [[0.0, 1.0], [0.3, 1.0], [0.1, 1.0], [0.5, 1.0]],           # a joint that never moves
    [[0.0], [1e-9], [2e-9]],                                    # tiny moves
], ids=["N2", "N3", "repeated", "repeated-thrice", "reversals", "still-joint", "tiny"])
@pytest.mark.parametrize("method", ["5455", "5555", "434"])
def test_awkward_via_points_plan_within_the_limits(points, method):
    points = np.array(points)
    plan = plan_min_time(points, PAPER, method)
    assert_valid_plan(plan, points)
    assert np.all(plan.durations > 0)
    assert peak_ratios(plan.trajectory).max() >= 1 - 1e-6


@pytest.mark.parametrize("start", [BoundaryState(), BoundaryState(0.01, 0.02, -0.05)])
def test_5455_on_two_and_three_points_meets_a_moving_boundary_state(start):
    for points in ([0.0, 0.2], [0.0, 0.2, 0.1]):
        plan = plan_min_time(points, PAPER, "5455", start=start, end=BoundaryState(0.0, 0.01))
        assert_valid_plan(plan, np.array(points)[:, None],
                          [start.velocity, start.acceleration, start.jerk], [0.0, 0.01, 0.0])


def test_no_motion_is_a_trivial_plan_of_short_segments():
    points = np.full((4, 2), 0.3)
    plan = plan_min_time(points, PAPER)
    assert plan.status == "trivial" and plan.iterations == 0
    np.testing.assert_array_equal(plan.durations, np.full(3, TRIVIAL_SEGMENT_DURATION))
    np.testing.assert_allclose(plan.trajectory.evaluate(np.linspace(0, plan.duration, 7)),
                               0.3, atol=1e-15)


def test_no_displacement_with_a_moving_start_still_plans():
    # the boundary state alone sets the time scale: the joint must turn around and return
    plan = plan_min_time([0.0, 0.0, 0.0], PAPER, start=BoundaryState(velocity=0.05))
    assert_valid_plan(plan, np.zeros((3, 1)), [0.05, 0, 0])


def test_long_sequences_use_a_subset_of_constraints_with_the_same_result(monkeypatch):
    rng = np.random.default_rng(11)
    points = rng.uniform(-0.5, 0.5, (60, 2))
    problem = TimingProblem(METHODS["5455"], points, PAPER.per_joint(2), np.zeros((3, 2)),
                            np.zeros((3, 2)), make_cost("time", {}))
    assert slsqp.slsqp_constraint_count(problem) < problem.num_constraints  # a subset
    subset = plan_min_time(points, PAPER)
    monkeypatch.setattr(slsqp, "_MIN_SLOTS", 10**6)            # every constraint
    full = plan_min_time(points, PAPER)
    assert_valid_plan(subset, points)
    assert subset.duration == pytest.approx(full.duration, rel=1e-4)


@pytest.mark.parametrize("log_duration", [-5000.0, 5000.0])
@pytest.mark.parametrize("cost", ["time", "time_jerk"])
def test_an_unusable_trial_step_has_a_finite_cost_and_no_direction(log_duration, cost):
    # SLSQP's line search tried steps of thousands in log durations on dense paths; an
    # infinite cost there was accepted as an iterate and NaN gradients followed
    rng = np.random.default_rng(3)
    points = np.cumsum(rng.uniform(-0.1, 0.1, (8, 2)), axis=0)
    problem = TimingProblem(METHODS["545"], points, PAPER.per_joint(2), np.zeros((3, 2)),
                            np.zeros((3, 2)), make_cost(cost, {}))
    z = np.full(problem.num_segments, -1.0)
    z[3] = log_duration
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        point = problem.point(z)
        ids = np.arange(problem.num_constraints)
        jacobian = problem.constraint_jacobian(point, ids)
        gradient = problem.objective_gradient(point, ids)
    assert np.isfinite(point.objective)
    assert np.isfinite(jacobian).all() and np.isfinite(gradient).all()
    assert not point.feasible


# The 38th path of benchmarks/bench_dense_paths.py (seed 7): 26 via points sampled evenly
# along 5 straight lines through these corners in 5 joints, as MoveIt sends a Cartesian path.
DENSE_PATH_CORNERS = np.array([
    [0.11138104620502579, -0.1013069028584197, -0.0132748213026892, 0.04852667948725331,
     0.0023608704733879826],
    [0.011000376472244486, -0.2095713488958517, -0.07791450342550027, -0.08575579340743417,
     -0.08267569939360041],
    [-0.09996811864517917, -0.2201322445420648, -0.120961524622698, -0.05970611879729279,
     -0.14841204000389896],
    [-0.23979480408811965, -0.27079919607506014, -0.04440731338380084, -0.13295467076212908,
     -0.177047509975962],
    [-0.16330248994775018, -0.29879481086176013, 0.07172992620103515, -0.0075341189775712525,
     -0.2338886185241953],
    [-0.09251339402116723, -0.37285971600029155, -0.036413062640476626, -0.026169806584121186,
     -0.20314688982395043]])


def test_a_dense_path_moved_by_rounding_plans_as_fast_as_given():
    # With scipy 1.17 one SLSQP run on the moved path stepped far outside the limits,
    # stayed there until its line search failed, and left a plan of 14.5 s where the
    # given path plans 5.8 s; the run continued from its best feasible point finds it.
    points = straight_line_path(26, DENSE_PATH_CORNERS)
    given = plan_min_time(points, PAPER, "5455")
    moved = plan_min_time(points * (1 + 1e-12), PAPER, "5455")
    assert_valid_plan(moved, points * (1 + 1e-12))
    assert moved.duration == pytest.approx(given.duration, rel=1e-2)


# --- re-planning from a moving state (what a splice does) -------------------------------

# The runtime's splice tests run a plan through these via points.
RUNNING_PATH = np.array([[0.0, 0.0, 0.0], [0.1, 0.05, 0.1], [0.25, 0.15, 0.2],
                         [0.45, 0.27, 0.2], [0.7, 0.42, 0.0]])
SPLICE_METHODS = ["5455", "545", "5555", "bspl5j"]     # they impose the start jerk


@pytest.fixture(scope="module")
def running():
    return plan_min_time(RUNNING_PATH, PAPER).trajectory


def remainder(trajectory, points, t):
    """The running plan from time t on: its state there (4, J), the via points still
    ahead with that state's position first, and the durations it takes between them."""
    state = trajectory.kinematics(t)
    ahead = trajectory.breakpoints > t
    return (state, np.vstack([state[0], points[ahead]]),
            np.diff(np.append(t, trajectory.breakpoints[ahead])))


@pytest.mark.parametrize("via, offset", [
    (None, 0.3), (None, 1.0), (None, 1.55), (None, 2.0), (None, 2.6), (None, 4.5),
    (1, 0.0), (2, 0.0), (3, 0.0),           # at a via point
    (1, 1e-3), (3, 1e-3),                   # just after one
    (2, -1e-3), (3, -1e-3),                 # just before one: a first segment of 1 ms
], ids=lambda value: "-" if value is None else f"{value:g}")
@pytest.mark.parametrize("warm", [False, True], ids=["own starts", "initial_durations"])
def test_replanning_the_rest_of_a_plan_from_its_state_is_no_slower(running, via, offset,
                                                                    warm):
    # (the problem report: t = 1.0 and 1.55 failed, 2.6 took 1.9x the running plan)
    t = offset if via is None else running.breakpoints[via] + offset
    state, points, durations = remainder(running, RUNNING_PATH, t)
    start = BoundaryState(*state[1:])
    # independent: the running plan's own timing from t is within the limits, so the plan
    # must be at least as fast; where the layout is the same (5455 splits its segments on
    # three via points) it reproduces the running plan itself
    continuation = interpolate(points, durations, start=start)
    assert peak_ratios(continuation).max() <= 1 + GIVEN_TIMING_TOLERANCE
    if len(points) != 3:
        times = np.linspace(0.0, continuation.duration, 41)
        np.testing.assert_allclose(continuation.evaluate(times),
                                   running.evaluate(np.minimum(t + times, running.duration)),
                                   atol=1e-12)
    plan = plan_min_time(points, PAPER, start=start,
                         initial_durations=durations if warm else None)
    assert_valid_plan(plan, points, state[1:], 0 * state[1:])
    assert plan.duration <= durations.sum() * (1 + 1e-6)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), num_points=st.integers(3, 7),
       num_joints=st.integers(1, 3), method=st.sampled_from(SPLICE_METHODS),
       fraction=st.floats(0.01, 0.99))
@example(seed=256, num_points=3, num_joints=2, method="545", fraction=0.27734375)  # 1 ulp
# the remaining timing 1.7e-12 outside, where the Newton step onto the limits misses
@example(seed=6, num_points=6, num_joints=1, method="545", fraction=0.3515625)
def test_a_reachable_moving_state_plans_the_remaining_via_points(seed, num_points, num_joints,
                                                                 method, fraction):
    rng = np.random.default_rng(seed)
    points = rng.uniform(-0.3, 0.3, (num_points, num_joints))
    running = plan_min_time(points, PAPER, method).trajectory
    state, remaining, durations = remainder(running, points, fraction * running.duration)
    start = BoundaryState(*state[1:])
    # A timing certainly exists when the running plan's own one is within the limits
    # here; it may not be on a different piece layout (5455 and 5555 split the segments
    # of two or three via points), where the remaining state can admit no timing at all.
    assume(peak_ratios(interpolate(remaining, durations, method, start)).max()
           <= 1 + GIVEN_TIMING_TOLERANCE)
    plan = plan_min_time(remaining, PAPER, method, start)
    assert_valid_plan(plan, remaining, state[1:], 0 * state[1:])
    # the warm start adds a start to the same ones: never slower than either (but for
    # round-off: the same optimum reached from another start, 1 ulp apart, was seen; and
    # for the resolution of the way back inside, when a run ends a hair outside)
    warm = plan_min_time(remaining, PAPER, method, start, initial_durations=durations)
    assert_valid_plan(warm, remaining, state[1:], 0 * state[1:])
    assert warm.duration <= plan.duration * (1 + 2 * feasibility._SECTION_RESOLUTION)
    # (moved exactly onto the limits if round-off left it a hair outside)
    assert warm.duration <= durations.sum() * (1 + 1e-8)


def test_a_feasible_initial_timing_is_one_more_start_and_an_infeasible_one_is_ignored():
    points = np.array([[0.0, 0.0], [0.1, 0.05], [-0.05, 0.1], [0.08, 0.0], [0.0, 0.0]])
    plain = plan_min_time(points, PAPER)
    slower = plan_min_time(points, PAPER, initial_durations=3 * plain.durations)
    assert_valid_plan(slower, points)
    assert slower.duration <= plain.duration
    too_fast = plan_min_time(points, PAPER, initial_durations=0.1 * plain.durations)
    np.testing.assert_array_equal(too_fast.durations, plain.durations)


# --- displacements too small to be motion ----------------------------------------------

@pytest.mark.parametrize("points", [
    [[0.0], [1e-300]],
    [[0.0], [2.2e-313], [0.0]],                                 # subnormal
    [[0.0], [5e-324], [1e-323], [5e-324]],                      # the smallest subnormals
    [[0.0, 0.0], [2.2e-313, 0.1], [1e-300, 0.2]],               # beside a moving joint
    [[0.0, 0.0], [1e-300, 0.0], [0.0, 0.1], [0.0, 0.2]],        # a segment of tiny motion
], ids=["1e-300", "subnormal", "smallest", "mixed", "tiny-segment"])
@pytest.mark.parametrize("start", [BoundaryState(), BoundaryState(velocity=0.05)],
                         ids=["rest", "moving"])
def test_negligible_displacements_plan_like_no_motion(points, start):
    # (the problem report: 2.2e-313 came back as a 4.4e60 s "optimal" plan)
    points = np.array(points)
    zeroed = np.where(np.abs(points) < 1e-200, 0.0, points)
    plan = plan_min_time(points, PAPER, start=start)
    reference = plan_min_time(zeroed, PAPER, start=start)
    assert plan.status == reference.status
    np.testing.assert_allclose(plan.durations, reference.durations, rtol=1e-9)
    assert_valid_plan(plan, points, [start.velocity, start.acceleration, start.jerk])


def test_the_motion_tolerance_is_what_the_limits_cover_in_a_nanosecond():
    tolerance = starts.motion_tolerance(PAPER.per_joint(1))[0]
    assert tolerance == pytest.approx(min(0.225e-9, 2.4e-18, 2.4e-27))    # V τ, A τ², J τ³
    assert plan_min_time([0.0, 0.5 * tolerance], PAPER).status == "trivial"
    # just above it a joint moves; such short rest-to-rest motions are jerk-bound, whose
    # time scales exactly as displacement^(1/3)
    above = plan_min_time([0.0, 2 * tolerance], PAPER)
    larger = plan_min_time([0.0, 1e-3], PAPER)
    assert above.status == "optimal"
    scaling = (2 * tolerance / 1e-3) ** (1 / 3)
    assert above.duration == pytest.approx(larger.duration * scaling, rel=1e-6)


@pytest.mark.parametrize("ends, free_cycle_state", [
    ("rest", False),        # closed form: v ∝ 1/s, a ∝ 1/s², j ∝ 1/s³
    ("moving", False),      # the state does not scale: a Newton step on the active peaks
    ("rest", True),         # a free cycle state scales along, closed form again
])
def test_a_slightly_infeasible_timing_is_scaled_back_inside(ends, free_cycle_state):
    points = np.array([[0.0, 0.0], [0.1, 0.05], [-0.05, 0.1], [0.08, 0.0], [0.0, 0.0]])
    start = BoundaryState(0.01, 0.02, 0.03) if ends == "moving" else BoundaryState()
    plan = plan_min_time(points, PAPER, start=start)
    problem = TimingProblem(METHODS["5455"], points, PAPER.per_joint(2),
                            start.derivatives(2, "start"), np.zeros((3, 2)),
                            make_cost("time", {}), free_cycle_state=free_cycle_state)
    on_limits = TimingPoint(problem, plan.durations)
    if free_cycle_state:    # some moving cycle state, timing scaled onto the limits
        moving = TimingPoint(problem, plan.durations, np.full((3, 2), 0.01))
        on_limits = feasibility.scale_timing(moving, feasibility.rest_scale(moving.ratios))
    assert on_limits.max_ratio == pytest.approx(1, abs=1e-7)
    squeezed = feasibility.scale_timing(on_limits, 1 - 1e-5)
    assert not squeezed.feasible
    restored = feasibility.feasible_step(squeezed)
    assert restored.feasible
    assert restored.max_ratio >= 1 - 1e-6                    # no more time than needed
    assert abs(restored.objective / squeezed.objective - 1) <= 2e-5
    if free_cycle_state:
        np.testing.assert_allclose(restored.coefficients, squeezed.coefficients, rtol=1e-9,
                                   atol=1e-15)


@settings(max_examples=50, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), num_points=st.integers(3, 9),
       method=st.sampled_from(["5455", "5555"]), squeeze=st.floats(1e-9, 1e-3))
def test_the_way_back_inside_gives_up_no_more_than_full_bisection(seed, num_points, method,
                                                                   squeeze):
    rng = np.random.default_rng(seed)
    points = rng.uniform(-0.2, 0.2, (num_points, 2))
    problem = TimingProblem(METHODS[method], points, PAPER.per_joint(2), np.zeros((3, 2)),
                            np.zeros((3, 2)), make_cost("time", {}))
    plan = plan_min_time(points, PAPER, method)
    near = feasibility.scale_timing(TimingPoint(problem, plan.durations), 1 - squeeze)
    assume(not near.feasible)
    # another feasible timing, in another direction
    stretched = TimingPoint(problem, plan.durations * rng.uniform(1, 2, num_points - 1))
    feasible = feasibility.scaled_onto_limits(stretched)
    assume(feasible is not None)
    back = feasibility.toward_feasible(near, feasible) or feasible
    assert back.feasible
    # the reference: 60 halvings of the same line for its last feasible point
    start, end = np.log(near.durations), np.log(feasible.durations)
    inside, outside = 1.0, 0.0
    for _ in range(60):
        middle = 0.5 * (inside + outside)
        if TimingPoint(problem, np.exp(start + middle * (end - start))).feasible:
            inside = middle
        else:
            outside = middle
    reference = TimingPoint(problem, np.exp(start + inside * (end - start)))
    assert back.objective <= reference.objective * (1 + 2 * feasibility._SECTION_RESOLUTION)


# --- infeasible and bad input ----------------------------------------------------------

@pytest.mark.parametrize("start, end, message", [
    (BoundaryState(velocity=[0.0, 0.5]), BoundaryState(),
     "start.velocity: joint 1 is 0.5, above its velocity limit 0.225"),
    (BoundaryState(acceleration=[-3.0, 0.0]), BoundaryState(),
     "start.acceleration: joint 0 is -3, above its acceleration limit 2.4"),
    (BoundaryState(jerk=[0.0, 2.5]), BoundaryState(),
     "start.jerk: joint 1 is 2.5, above its jerk limit 2.4"),
    (BoundaryState(), BoundaryState(velocity=[-0.3, 0.0]),
     "end.velocity: joint 0 is -0.3, above its velocity limit 0.225"),
    (BoundaryState(), BoundaryState(jerk=[0.0, -2.41]),
     "end.jerk: joint 1 is -2.41, above its jerk limit 2.4"),
    # 0.2 + 1.2² / (2·2.4) = 0.5 > 0.225 whatever the jerk does
    (BoundaryState(velocity=[0.2, 0.0], acceleration=[1.2, 0.0]), BoundaryState(),
     "start: joint 0's velocity 0.2 and acceleration 1.2 overshoot its velocity limit"),
    # arriving decelerating means it was faster just before
    (BoundaryState(), BoundaryState(velocity=[0.0, 0.1], acceleration=[0.0, -1.5]),
     "end: joint 1's velocity 0.1 and acceleration -1.5 overshoot its velocity limit"),
    (BoundaryState(acceleration=[2.4, 0.0], jerk=[0.5, 0.0]), BoundaryState(),
     "start.jerk: joint 0's acceleration is at its limit 2.4 and its jerk pushes it past"),
    (BoundaryState(velocity=[0.0, 0.225], jerk=[0.0, 1.0]), BoundaryState(),
     "start.jerk: joint 1's velocity is at its limit 0.225 and its jerk pushes it past"),
    # at the end time runs backwards: arriving on the limit, the velocity was above it
    # just before if the jerk is positive (with zero acceleration)
    (BoundaryState(), BoundaryState(velocity=[0.0, 0.225], jerk=[0.0, 0.1]),
     "end.jerk: joint 1's velocity is at its limit 0.225 and its jerk pushes it past"),
    (BoundaryState(), BoundaryState(acceleration=[-2.4, 0.0], jerk=[0.1, 0.0]),
     "end.jerk: joint 0's acceleration is at its limit 2.4"),
])
def test_impossible_boundary_states_are_named(start, end, message):
    with pytest.raises(InfeasibleError, match=message.replace("(", r"\(").replace(")", r"\)")):
        plan_min_time([[0.0, 0.0], [0.1, 0.1], [0.2, 0.0]], PAPER, start=start, end=end)


def test_a_boundary_state_no_timing_can_meet_is_infeasible_with_a_named_joint():
    # Within every plain bound, but a large jerk at the start of a short move: the
    # polynomials either overshoot the velocity (long) or the jerk (short).
    with pytest.raises(InfeasibleError, match=r"limits: no timing with this start and end "
                                               r"state keeps joint 0's \w+ within"):
        plan_min_time([0.0, -0.01], PAPER, start=BoundaryState(0.1, 0.5, 2.0))


@pytest.mark.parametrize("arguments, message", [
    (dict(cost="fastest"), "cost: unknown cost 'fastest'"),
    (dict(cost="time", jerk_weight=1.0), "cost_options: 'jerk_weight' is not an option of "
                                         "cost 'time'"),
    (dict(cost="time_jerk", energy_weight=1.0), "cost_options: 'energy_weight' is not an "
                                                "option of cost 'time_jerk'"),
    (dict(cost="time_energy", jerk_weight=1.0), "cost_options: 'jerk_weight'"),
    (dict(cost="time_jerk", jerk_weight=-1.0), "cost_options.jerk_weight: must be one number"),
    (dict(cost="time_jerk", jerk_weight=[1.0, 2.0]), "cost_options.jerk_weight: must be one"),
    (dict(cost="time_jerk", time_weight=0.0), "cost_options.time_weight: must be positive"),
    (dict(cost="time_energy", energy_weight=float("nan")), "cost_options.energy_weight: must "
                                                           "be finite"),
    (dict(limits=(0.2, 2.0, 2.0)), "limits: must be a Limits, got tuple"),
    (dict(limits=Limits(0.2, -1.0, 2.0)), "limits.acceleration: must be positive"),
    (dict(limits=Limits(0.2, [1.0, 2.0, 3.0], 2.0)), "limits.acceleration: need one value or 2"),
    (dict(method="quintic"), "method: unknown method 'quintic'"),
    (dict(method="434", start=BoundaryState(jerk=0.1)), "start.jerk: method '434' cannot "
                                                         "impose it"),
    (dict(positions=[[0.0, 0.0]]), "positions: need at least 2 via points"),
    (dict(positions=[[0.0, float("nan")], [1.0, 1.0]]), "positions: must be finite"),
    (dict(start=(0.0, 0.0, 0.0)), "start: must be a BoundaryState"),
    (dict(initial_durations=[1.0]), "initial_durations: need 2 segment durations for 3 via "
                                    "points, got shape (1,)"),
    (dict(initial_durations=[[1.0, 1.0]]), "initial_durations: need 2 segment durations"),
    (dict(initial_durations=2.0), "initial_durations: need 2 segment durations"),
    (dict(initial_durations=[1.0, 0.0]), "initial_durations: must be positive, got 0"),
    (dict(initial_durations=[1.0, -2.0]), "initial_durations: must be positive, got -2"),
    (dict(initial_durations=[1.0, float("inf")]), "initial_durations: must be finite"),
    (dict(initial_durations=["fast", 1.0]), "initial_durations: must be numbers"),
])
def test_bad_requests_are_planning_errors_naming_the_field(arguments, message):
    request = dict(positions=[[0.0, 0.0], [0.1, 0.2], [0.3, 0.1]], limits=PAPER)
    request.update(arguments)
    with pytest.raises(PlanningError, match=message.replace("(", r"\(").replace(")", r"\)")):
        plan_min_time(**request)


def test_timing_point_survives_an_unsolvable_timing():
    # SLSQP may try absurd steps; such a point must read as far outside the limits
    problem = TimingProblem(METHODS["5455"], np.array([[0.0], [1.0], [0.0], [1.0]]),
                            PAPER.per_joint(1), np.zeros((3, 1)), np.zeros((3, 1)),
                            make_cost("time", {}))
    point = TimingPoint(problem, np.array([1e-300, 1.0, 1e300]))
    assert not point.feasible and np.isfinite(point.max_ratio)
