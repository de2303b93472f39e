"""SLSQP over log durations: the full optimizer, for every method.

Its QP is dense (O(n³) per iteration), so it is the reference and the driver for short
sequences and for methods whose response does not decay along the path (5455's −1 mode
couples every segment to every other). On long sequences SLSQP sees only the largest
ratios (``_ConstraintSlots``): its QP grows as constraints × variables², and that subset
gave the same optimum at a fraction of the cost.
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy.optimize import minimize

from .feasibility import feasible_results
from .model import Run, TimingPoint, TimingProblem
from .subsampled import COARSE_SEGMENTS, turns_gently

# SLSQP stops when the scaled objective (see _objective_scale) changes by less than
# _FTOL between iterations, _LONG_FTOL from _LONG_VARIABLES on. scipy 1.11's and 1.17's
# SLSQP (rewritten in 1.16) stopped within 5e-10 of each other on paper-size cases at
# 1e-7, but 1.6e-6 apart on a 100-point path, where 1e-8 brings them within 1e-8 for
# 10-20 % more iterations.
_FTOL, _LONG_FTOL, _LONG_VARIABLES = 1e-7, 1e-8, 50
# Iteration cap: a fixed part plus a part per variable (converging runs took up to
# ~3.6 per variable on jerk-bound sequences; beyond the cap SLSQP only crawls along a
# switch of the binding peak, within ~1e-5 of its final value).
_BASE_ITERATIONS, _ITERATIONS_PER_VARIABLE = 100, 3
# From a start outside the limits, the runs that got inside took at most 38 iterations
# (p99 23, of 159 in scans of splices), while some hopeless ones ran to the full cap.
_INFEASIBLE_START_ITERATIONS = 50
# On long sequences SLSQP sees only this many of the largest peak ratios (see
# _ConstraintSlots): per duration variable, and at least.
SLOTS_PER_VARIABLE = 1.5
_MIN_SLOTS = 60
# On a path that turns gently (a sampled Cartesian path) up to COARSE_SEGMENTS, the
# ratios near their limits outnumbered the slots (1.6 binding per variable at one 545
# optimum), the largest changed from step to step, and SLSQP stopped in plans 8 % longer
# on geometric mean than with every constraint in view, up to 1.75x (bench_dense_paths.py
# --every-constraint). 3 and 4 per variable were as erratic; 6 came within 0.1 %, for
# 2.7x the compute. Beyond, 6 took 5455 27-79 s at 151-200 points (bench_scale.py --path
# dense).
_GENTLE_SLOTS_PER_VARIABLE = 6
# Norm of the scaled objective's gradient in log durations at the start (see
# _objective_scale).
_START_GRADIENT_NORM = 0.5


def slots_per_variable(problem: TimingProblem) -> float:
    """How many of the largest peak ratios SLSQP sees per variable on long sequences."""
    gentle = problem.num_segments <= COARSE_SEGMENTS and turns_gently(problem)
    return _GENTLE_SLOTS_PER_VARIABLE if gentle else SLOTS_PER_VARIABLE


def slsqp_constraint_count(problem: TimingProblem) -> int:
    """How many peak constraints SLSQP sees (see _ConstraintSlots)."""
    slots = _ConstraintSlots(problem, slots_per_variable(problem))
    return problem.num_constraints if slots.ids is None else slots.size


class _ConstraintSlots:
    """Which peak constraints SLSQP sees: all, or on long sequences the ``size`` largest
    ratios of the current point.

    SLSQP needs a fixed number of constraints; "the k-th largest ratio ≤ 1" for every slot
    is the same feasible set as all ratios ≤ 1, at a fraction of the QP's size (it grows
    as constraints × variables²) and of the adjoint solves. A constraint keeps its slot
    while it stays among the largest, so the multipliers SLSQP carries stay attached to
    the same constraint; only near-inactive slots change hands.
    """

    def __init__(self, problem: TimingProblem, per_variable: float):
        total = problem.num_constraints
        self.size = max(_MIN_SLOTS, int(per_variable * problem.num_segments))
        # slots pay off only where they leave out most constraints
        self.ids = None if 2 * self.size >= total else np.zeros(0, dtype=int)
        self.all = np.arange(total)

    def constraint_ids(self, point: TimingPoint) -> np.ndarray:
        """The ids (into ``point.ratios.ravel()``) SLSQP sees at ``point``, chosen once per
        point."""
        if point.constraint_ids is None:
            point.constraint_ids = self.all if self.ids is None else self._assign(point.ratios)
        return point.constraint_ids

    def _assign(self, ratios: np.ndarray) -> np.ndarray:
        flat = ratios.ravel()
        top = np.argpartition(-flat, self.size - 1)[:self.size]
        if not len(self.ids):
            self.ids = np.sort(top)
            return self.ids
        kept = np.isin(self.ids, top)
        entering = top[~np.isin(top, self.ids)]
        ids = self.ids.copy()
        ids[~kept] = entering
        self.ids = ids
        return ids


def _objective_scale(problem: TimingProblem, start: TimingPoint) -> float:
    """What SLSQP's objective is divided by: for the time cost, what gives its gradient in
    log durations (h) the norm _START_GRADIENT_NORM at the start; the start's value for
    the integral costs.

    SLSQP's quasi-Newton model of the curvature starts as the identity. Scaled to 1 at the
    start, the time's gradient h / Σh has norm about 1/√S, and on 100-200 segments SLSQP
    took 1.5 iterations per variable to learn the scale. Norm 3 halved the iterations on
    random walks, but on densely sampled straight-line paths (MoveIt-like), whose plans
    are chaotic whatever the scale (a 1e-12 change of it moved them by up to 6x), it gave
    plans 16 % longer (geometric mean of 60); norm 1 8 %, norm 0.5 1 %, within that
    class's noise. At 0.5: 5455 on 200-point walks 0.55-0.6x the time, random cases 0.83-0.96x,
    optima as close. The integral costs' gradients are not h: the jerk's grows as h^-5,
    and at that scale SLSQP's steps reached durations where the cost overflows; they keep
    the start's value as the scale.
    """
    if problem.cost.name != "time":
        return start.objective
    return float(np.linalg.norm(start.durations)) / _START_GRADIENT_NORM


def _iteration_cap(start: TimingPoint, num_variables: int) -> int:
    cap = _BASE_ITERATIONS + _ITERATIONS_PER_VARIABLE * num_variables
    return cap if start.feasible else min(cap, _INFEASIBLE_START_ITERATIONS)


def solve_slsqp(problem: TimingProblem, start: TimingPoint,
                per_variable: float | None = None) -> Run:
    """SLSQP from ``start``, keeping the best feasible point it evaluated on the way.
    ``per_variable``: the constraints it sees per variable on long sequences (default
    ``slots_per_variable``).

    A run that stops without converging is run once more from the best feasible point it
    reached, with a fresh curvature model. On densely sampled paths (bench_dense_paths)
    SLSQP's steps went far outside the limits, stayed outside until its line search
    failed, and left a plan up to 3.5x the time the second run finds.
    """
    if per_variable is None:
        per_variable = slots_per_variable(problem)
    run = _run_from(problem, start, per_variable)
    if run.converged:
        return run
    reached = feasible_results(run)
    if not reached:
        return run
    restart = min(reached, key=lambda point: point.objective)
    again = _run_from(problem, restart, per_variable)
    best = min([restart] + ([again.best_feasible] if again.best_feasible else []),
               key=lambda point: point.objective)
    return Run(again.point, best, run.iterations + again.iterations, again.converged)


def _run_from(problem: TimingProblem, start: TimingPoint, per_variable: float) -> Run:
    """One SLSQP run from ``start``, keeping the best feasible point it evaluated."""
    scale = _objective_scale(problem, start)
    slots = _ConstraintSlots(problem, per_variable)
    best: list[TimingPoint] = []
    newest: dict[bytes, TimingPoint] = {}   # SLSQP asks for values, then gradients, there

    def visit(z) -> TimingPoint:
        key = z.tobytes()
        if key in newest:
            return newest[key]
        newest.clear()
        point = newest[key] = problem.point(z)
        if point.feasible and (not best or point.objective < best[0].objective):
            best[:] = [point]
        return point

    def objective(z):
        return visit(z).objective / scale

    def objective_gradient(z):
        point = visit(z)
        return problem.objective_gradient(point, slots.constraint_ids(point)) / scale

    def constraints(z):
        point = visit(z)
        return 1.0 - point.ratios.ravel()[slots.constraint_ids(point)]

    def constraint_jacobian(z):
        point = visit(z)
        return -problem.constraint_jacobian(point, slots.constraint_ids(point))

    def report(z):
        point = visit(z)
        problem.watch.iteration(point.objective, point.max_ratio)

    z0 = problem.variables(start)
    with warnings.catch_warnings():
        # scipy < 1.12 warns when a line-search step leaves the bounds, and clips it back:
        # nothing a caller can act on (issue 14: a valid start state printed it)
        warnings.filterwarnings("ignore", "Values in x were outside bounds", RuntimeWarning)
        result = minimize(objective, z0, jac=objective_gradient, callback=report,
                          method="SLSQP", bounds=problem.bounds(start),
                          constraints={"type": "ineq", "fun": constraints,
                                       "jac": constraint_jacobian},
                          options={"maxiter": _iteration_cap(start, len(z0)),
                                   "ftol": _FTOL if len(z0) < _LONG_VARIABLES else _LONG_FTOL})
    return Run(visit(result.x), best[0] if best else None, int(result.nit),
                bool(result.success))

