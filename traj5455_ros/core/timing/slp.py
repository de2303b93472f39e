"""Sequential linear programming with a trust region, on a sparse constraint Jacobian.

Minimum-time solutions are typically vertices (as many active peaks as durations), where
the linear model steps straight to the optimum of its active set and converges like
Newton's method. Each iteration solves one LP with HiGHS (``linprog(method="highs")`` on
scipy.sparse): minimize the linearized total time inside a box of half-width Δ in log
durations, with every peak ratio that can come near its limit inside the box linearized
to ≤ 1 and elastic (slack at a price ``_PENALTY``, so the LP is never infeasible and an
infeasible start works its way in). The merit is the scaled cost plus ``_PENALTY`` times
the total excess of the exact peaks; Δ grows after good steps and shrinks after poor ones.

From rest, every trial is scaled in closed form onto the limits (``rest_scale``), so
every iterate is feasible and exactly on its tightest limit. The cost per iteration is
one interpolation, one exact-peak pass, one banded Jacobian (``banded.py``) and one
sparse LP: linear in N for methods whose response decays.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog
from scipy.sparse import csr_matrix, eye as sparse_eye, hstack

from .banded import banded_ratio_jacobian
from .feasibility import scaled_onto_limits, segment_time_factors
from .model import ORDERS, Run, TimingPoint, TimingProblem

# Methods whose interpolation response decays along the path: a band of 20 segments
# holds their Jacobian to 1e-8 relative, of 12 to ~1e-4 (measured on random walks; 5455,
# 545 and 445 carry modes that do not decay, and get the exact Jacobian). The LP only
# needs a model good enough to step on, and 12 takes 40 % fewer solves than 20.
DECAYING_METHODS = frozenset({"434", "5555", "bspl5j", "spl3j"})
BAND = 12
# From this many segments on SLP plans those methods (see slp_applies). On 6-joint
# random walks (benchmarks/bench_scale.py) SLSQP took 0.25/0.18 s at 100 points for
# 5555/bspl5j; at 200 SLP 0.35/0.39 s and SLSQP 1.22/0.82 s, and SLSQP's dense QP grows
# as N³ (538 s at 1000, before slsqp._objective_scale).
SLP_FROM_SEGMENTS = 150
# Price of one unit of peak-ratio excess against the scaled cost (≈ 1 at the start):
# far above any multiplier of a ratio constraint, so the merit is an exact penalty.
_PENALTY = 100.0
# Trust region in log duration: initial, largest, and the smallest before giving up.
_RADIUS, _MAX_RADIUS, _MIN_RADIUS = 0.1, 0.5, 1e-10
# A ratio takes part in the LP when a step to the edge of the box could bring it to the
# limit: order m scales as h^-m, with this much room for a non-uniform step.
_REACH = 2.0
# Stop when the model predicts less decrease of the scaled merit than this per unit of
# radius (a first-order measure: a radius shrunk by rejected steps alone is no optimum),
# or when the merit fell by less than _STALL (relative) over the last _STALL_ITERATIONS:
# near an optimum that is no vertex the LP steps gain little per iteration. 2e-5 took
# 1.24x the time of 5e-5 (5555 and bspl5j random walks of 151-1000 points, seeds 0 and 1)
# for a mean Σh 3e-5 lower.
_TOLERANCE = 1e-7
_STALL, _STALL_ITERATIONS = 5e-5, 5
# Rounds of per-segment scaling before the first LP (see _segment_scaling).
_SCALING_ROUNDS = 10
_ACCEPT, _EXPAND = 0.1, 0.75
# Each duration's share of the radius: times _DAMPING when an accepted step takes it to
# the other edge of its box than the last one did, back up to 1 (divided by it) when it
# goes to the same edge again. Near an optimum that is no vertex most durations at the
# box's edge swap sides at every step (57 of 65 on a 400-point walk), and the radius can
# grow only once the zigzag is damped: 400 points took 21 iterations instead of 82, over
# 5555 and bspl5j at 151-1000 points 0.78x the time, as close to SLSQP's optimum.
_DAMPING = 0.7
# Linearized ratios aim this far inside the limits from a moving state, and HiGHS holds
# the LP's rows to a tenth of it (its default 1e-7 left steps that only halved a 1e-8
# excess next to a millisecond segment). Without presolve the same 82 steps, to the same
# optimum, took 15-20 % less time on a 400-point random walk with scipy 1.17, 4 % with
# 1.11 (one run each, same iterates on both).
_MARGIN = 1e-9
_HIGHS_OPTIONS = {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10,
                  "presolve": False}
_MAX_ITERATIONS = 200


def slp_serves(problem: TimingProblem) -> bool:
    """SLP can optimize this problem: the time cost over durations alone (the integral
    costs have a curved objective whose optima are no vertices; a free cycle state is
    SLSQP's)."""
    return problem.cost.name == "time" and not problem.free_cycle_state


def slp_applies(problem: TimingProblem) -> bool:
    """SLP plans long paths (from SLP_FROM_SEGMENTS) of the methods with a band; SLSQP
    the shorter ones, the other methods, the integral costs and a free cycle state."""
    return (slp_serves(problem) and problem.method.name in DECAYING_METHODS
            and problem.num_segments >= SLP_FROM_SEGMENTS)


def jacobian_band(problem: TimingProblem) -> int:
    if problem.method.name in DECAYING_METHODS:
        return min(BAND, problem.num_segments)
    return problem.num_segments


def _on_limits(point: TimingPoint) -> TimingPoint:
    """From rest: the uniformly scaled point exactly on its tightest limit."""
    if not point.problem.at_rest or point.system is None:
        return point
    return scaled_onto_limits(point) or point


def _segment_scaling(point: TimingPoint) -> TimingPoint:
    """From rest: the best of a few rounds of scaling each segment by its own pieces'
    time factor (ratio^(1/m), velocity 1/h, acceleration 1/h², jerk 1/h³), each round
    scaled back onto the limits.

    It brings the chord start within a few per cent of the optimum at the cost of one
    evaluation per round, and into the basin SLSQP finds: from the chord start itself SLP
    stopped 0.9-1.2 % higher on random walks of 50-200 points, from here within 2e-6.
    """
    problem = point.problem
    best = point
    for _ in range(_SCALING_ROUNDS):
        per_segment = segment_time_factors(point)
        if not np.all(per_segment > 0):
            break
        point = _on_limits(TimingPoint(problem, point.durations * per_segment))
        if point.feasible and point.objective < best.objective:
            best = point
    return best


def _merit(point: TimingPoint, scale: float) -> float:
    return point.objective / scale + _PENALTY * float(np.maximum(point.ratios - 1, 0).sum())


def solve_slp(problem: TimingProblem, start: TimingPoint) -> Run:
    """Trust-region SLP from ``start``, keeping the best feasible point on the way."""
    scale = start.objective
    band = jacobian_band(problem)
    point = _on_limits(start)
    if problem.at_rest and point.feasible:
        point = _segment_scaling(point)
    best = point if point.feasible else None
    radius, merit = _RADIUS, _merit(point, scale)
    share = np.ones(problem.num_segments)
    last_edge = np.zeros(problem.num_segments)      # -1, 0, +1: where the last step went
    order = np.repeat(ORDERS, point.ratios[0].size)
    iterations, converged = 0, False
    history = [merit]
    while iterations < _MAX_ITERATIONS:
        iterations += 1
        if len(history) > _STALL_ITERATIONS and \
                history[-_STALL_ITERATIONS - 1] - merit <= _STALL * abs(merit):
            converged = point.feasible
            break
        reach = np.exp(_REACH * order * radius)
        ids = np.flatnonzero(point.ratios.ravel() * reach >= 1)
        rivals = np.flatnonzero(point.runner_ups[0].ravel() * reach >= 1)
        z = problem.variables(point)
        step, predicted = _lp_step(point, ids, rivals, band, radius * share, scale)
        problem.watch.iteration(point.objective, point.max_ratio)
        if predicted <= _TOLERANCE * radius:
            converged = True
            break
        trial = _on_limits(problem.point(z + step))
        trial_merit = _merit(trial, scale)
        quality = (merit - trial_merit) / predicted
        edge = np.where(np.abs(step) >= 0.99 * radius * share, np.sign(step), 0.0)
        if quality >= _ACCEPT:
            share[(edge != 0) & (edge == -last_edge)] *= _DAMPING
            again = (edge != 0) & (edge == last_edge)
            share[again] = np.minimum(share[again] / _DAMPING, 1.0)
            last_edge = edge
            point, merit = trial, trial_merit
            if point.feasible and (best is None or point.objective < best.objective):
                best = point
            if quality >= _EXPAND and edge.any():
                radius = min(2 * radius, _MAX_RADIUS)
        else:
            radius = 0.25 * (np.abs(step) / share).max()
        history.append(merit)
        if radius < _MIN_RADIUS:
            break
    return Run(point, best, iterations, converged)


def _lp_step(point: TimingPoint, ids: np.ndarray, rivals: np.ndarray, band: int,
             box: np.ndarray, scale: float) -> tuple[np.ndarray, float]:
    """The LP step (S,) in log durations, within ±``box`` (S,), and the decrease of the
    merit it predicts (rows: ``_linearized_rows``)."""
    segments = point.problem.num_segments
    gradient = point.durations / scale          # d Σh / d log h, scaled
    excess = float(np.maximum(point.ratios - 1, 0).sum())
    jacobian, bound = _linearized_rows(point, ids, rivals, band, box)
    if jacobian.shape[0]:
        # outside the limits, slacks: ratio + J d − s ≤ 1, s ≥ 0, priced at _PENALTY (a
        # point inside needs none, d = 0 is feasible, and they doubled HiGHS's time)
        elastic = jacobian.shape[0] if excess > 0 else 0
        matrix = hstack([jacobian, -sparse_eye(elastic)], format="csr") if elastic \
            else jacobian
        cost = np.concatenate([gradient, np.full(elastic, _PENALTY)])
        bounds = np.concatenate([np.stack([-box, box], axis=1),
                                 np.tile([0.0, np.inf], (elastic, 1))])
        result = linprog(cost, A_ub=matrix, b_ub=bound, bounds=bounds,
                         method="highs", options=_HIGHS_OPTIONS)
        if result.status != 0:
            return np.zeros(segments), 0.0
        step, model = result.x[:segments], float(result.fun)
    else:       # nothing can come near its limit: the box alone
        step = -box
        model = float(gradient @ step)
    # the merit's model: cost change plus the excess left in the slacks, against the
    # excess now (constraints outside the LP are assumed to stay within)
    return step, _PENALTY * excess - model


def _linearized_rows(point: TimingPoint, ids: np.ndarray, rivals: np.ndarray, band: int,
                     box: np.ndarray) -> tuple[csr_matrix, np.ndarray]:
    """The LP's rows J d ≤ bound (csr (R, S), (R,)): the ratios of ``ids`` linearized at
    their peaks, those of ``rivals`` also at their runner-up extreme
    (``TimingPoint.runner_ups``), less those no step inside ±``box`` can bring to their
    bound.

    Where two extremes are nearly equal the peak passes from one to the other within the
    box, and the linearization of one alone erred by 0.4-0.8 of the step (a jerk at a
    piece's end and inside it), so that every step was rejected, however short, and SLP
    stopped 1.6e-4 to 1.3e-3 above SLSQP's optimum. The rows that cannot bind were a
    sixth of them on a 1000-point random walk (half of the first LP's); without them
    HiGHS took 0.84x the time, to the same steps within 1e-11.
    """
    segments = point.problem.num_segments
    if not len(ids):
        return csr_matrix((0, segments)), np.zeros(0)
    runner_up_ratios, runner_up_locations = point.runner_ups
    rows = np.concatenate([ids, rivals])
    ratios = np.concatenate([point.ratios.ravel()[ids], runner_up_ratios.ravel()[rivals]])
    locations = np.concatenate([point.locations.ravel()[ids],
                                runner_up_locations.ravel()[rivals]])
    jacobian = banded_ratio_jacobian(point, rows, band, locations, ratios)
    # from a moving state nothing scales onto the limits afterwards: aim a margin inside
    bound = 1 - (0.0 if point.problem.at_rest else _MARGIN) - ratios
    reachable = np.flatnonzero(abs(jacobian) @ box > bound)
    return jacobian[reachable], bound[reachable]
