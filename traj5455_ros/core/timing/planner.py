"""``plan_min_time``: the fastest timing of a method's trajectory within per-joint limits.

The measured advice of docs/method.md is followed: scaled objective, chord-length start
scaled in closed form onto the limits, one BLAS thread, several starts when the boundary
state is not rest.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from enum import Enum
from functools import partial

import numpy as np

from ..boundary import BoundaryState
from ..costs import make_cost
from ..errors import InfeasibleError, PlanningError
from ..inputs import as_durations, check_planning_range
from ..interpolation import boundary_derivatives, check_points
from ..limits import Limits
from ..assembly import COEFFICIENTS_PER_PIECE
from ..methods import get_method
from ..trajectory import Trajectory
from .blas import single_blas_thread
from .feasibility import (check_boundary_feasible, feasible_results, feasible_step,
                          infeasible_message, toward_feasible)
from .model import GIVEN_TIMING_TOLERANCE, TimingPoint, TimingProblem
from .progress import Watch
from .slp import DECAYING_METHODS, slp_applies, slp_serves, solve_slp
from .slsqp import SLOTS_PER_VARIABLE, slsqp_constraint_count, solve_slsqp
from .starts import chord_timing, displacements, starting_points
from .subsampled import COARSE_SEGMENTS, densely_sampled, subsampled_start

# every piece well defined for a streamer while costing nothing noticeable.
TRIVIAL_SEGMENT_DURATION = 1e-3
# Plans whose dense Jacobian (SLSQP's) would need more memory than this are refused up
# front rather than failing with MemoryError after minutes.
PLANNING_MEMORY_BOUND = 4 * 2 ** 30
# A solver's stopping point at most this far outside the limits (relative) is restored
# by SLP when the closed-form or Newton step cannot.
_RESTORE_REACH = 1e-3
# Densely sampled paths of fewer segments than this are also planned by SLSQP from the
# chord start, and the better plan is kept: SLP alone planned 150 segments 12 % longer
# than SLSQP 149 (a straight-line path of 3 joints). On bench_scale.py --path dense at
# 151-200 points (5555 and bspl5j, 3 seeds, 24 plans) Σh 0.929x on geometric mean (0.84
# to 1.0, 17 plans shorter by more than 1 %), for a median 3.9 s of compute instead of
# 0.5 (at most 10.9 s); at 225-250 points SLSQP's plans were as often longer as shorter.
_SLSQP_ON_DENSE_PATHS_BELOW = 200


class PlanStatus(str, Enum):
    """How a timing was found; ``.value`` is the text the outcome, CLI and JSON show."""

    OPTIMAL = "optimal"                 # the solver converged
    NOT_CONVERGED = "not_converged"     # stopped early; the plan is still within the limits
    TRIVIAL = "trivial"                 # no motion: any timing is exact
    USER_TIMING = "user timing"         # the request gave the timing; nothing was optimized


@dataclass(frozen=True)
class Plan:
    """A planned trajectory and how the planner got there (``status``: a PlanStatus).
    ``cost`` is the cost's name and ``objective`` its value at ``durations``.
    """

    trajectory: Trajectory
    durations: np.ndarray       # (N-1,) seconds
    duration: float
    iterations: int
    compute_seconds: float
    status: PlanStatus
    method: str
    cost: str
    objective: float


def dense_jacobian_bytes(problem: TimingProblem) -> int:
    """Memory of SLSQP's dense Jacobian and its adjoint solves: constraints × pieces."""
    pieces = problem.layout.num_pieces
    constraints = slsqp_constraint_count(problem)
    return 8 * constraints * ((2 * COEFFICIENTS_PER_PIECE + 6) * pieces + problem.num_segments)


def check_memory(problem: TimingProblem) -> None:
    """PlanningError up front when the plan would need more than PLANNING_MEMORY_BOUND."""
    if slp_applies(problem):
        return      # linear in N (banded Jacobian in bounded chunks)
    need = dense_jacobian_bytes(problem)
    if need > PLANNING_MEMORY_BOUND:
        hint = ("; method '5555' plans long paths in memory linear in N"
                if problem.method.name not in DECAYING_METHODS else "")
        raise PlanningError(
            f"positions: {problem.num_points} via points need about {need / 2**30:.3g} GiB "
            f"to plan with method {problem.method.name!r} and cost {problem.cost.name!r}, "
            f"above the bound of {PLANNING_MEMORY_BOUND / 2**30:g} GiB{hint}")


def _default_solver(problem: TimingProblem):
    """SLP where it applies (``slp_applies``), else SLSQP."""
    return solve_slp if slp_applies(problem) else solve_slsqp


def optimize_timing(problem: TimingProblem, context: str = "limits",
                    initial: np.ndarray | None = None, solver=None
                    ) -> tuple[TimingPoint, int, bool]:
    """The best feasible point over all starts: (point, solver iterations, converged).

    ``initial`` (S,): durations to start from as well, if they are within the limits up to
    GIVEN_TIMING_TOLERANCE (then moved exactly inside); the result is then never worse by
    the cost than they are. ``solver``: ``solve_slp`` or ``solve_slsqp``; by default
    ``_default_solver`` (SLSQP is the full optimizer, also the benchmarks' reference).
    """
    # a free cycle state starts at rest
    state = np.zeros_like(problem.limits) if problem.free_cycle_state else None
    shape = TimingPoint(problem, chord_timing(problem.points, problem.limits), state)
    given = None
    if initial is not None:
        given = TimingPoint(problem, initial, state)
        # a timing within the limits but for round-off is moved onto them, not ignored;
        # where the step misses (next to a short segment, seen 1.7e-12 outside) it is
        # still a start a hair outside, which the solver takes inside
        given = ((feasible_step(given) or given)
                 if given.max_ratio <= 1 + GIVEN_TIMING_TOLERANCE else None)
    starts, least = starting_points(problem, shape, given)
    solve = solver or _default_solver(problem)
    runs = [(solve, start) for start in starts]
    if problem.at_rest and slp_applies(problem) and densely_sampled(problem):
        # A MoveIt-like path (subsampled.py): its start replaces the chord start (from rest
        # the first), from which SLP ended 1.2-5.5x longer on all 22 such paths measured, in
        # as much compute again. Where SLSQP plans it did not pay: 5555 at 80-120 points
        # reached the same plans without it; 5455 and 545 8-17 % shorter ones at 100-200
        # points, but longer ones at 300-400, and each start costs N³ there.
        chord = starts[0]
        runs[0] = (solve, subsampled_start(problem, _plan_subsample) or chord)
        if solver is None and problem.num_segments < _SLSQP_ON_DENSE_PATHS_BELOW:
            runs.append((solve_slsqp, chord))
    found, near_misses, iterations = [], [], 0
    for run_solver, start in runs:
        run = run_solver(problem, start)
        iterations += run.iterations
        least = min([least, run.point], key=lambda p: p.max_ratio)
        # a feasible start is one of them, at worst
        candidates = feasible_results(run)
        if not candidates and run.point.max_ratio <= 1 + _RESTORE_REACH and slp_serves(problem):
            # next to a millisecond segment one Newton step can miss; the elastic LP steps
            # of SLP find the way in (SLSQP's stopping point differed by 1e-7 between
            # scipy 1.11 and 1.17 there, inside in one and a hair outside in the other)
            restored = solve_slp(problem, run.point)
            iterations += restored.iterations
            candidates = [p for p in (restored.best_feasible,) if p]
        if candidates:
            found.append((min(candidates, key=lambda p: p.objective), run.converged))
        if run.point.max_ratio <= 1 + _RESTORE_REACH and not run.point.feasible:
            near_misses.append(run.point)
    if not found:
        raise InfeasibleError(infeasible_message(least, context))
    point, converged = min(found, key=lambda pair: pair[0].objective)
    for near in near_misses:
        # a run that ended a hair outside, better than every feasible result: the way
        # back toward the best feasible one keeps almost all of its gain
        if near.objective < point.objective:
            back = toward_feasible(near, point)
            if back is not None and back.objective < point.objective:
                point = back
    return point, iterations, converged


def _plan_subsample(problem: TimingProblem) -> tuple[TimingPoint, int, bool]:
    """The plan of a subsample, only a start (subsampled.py): up to COARSE_SEGMENTS by
    SLSQP with random walks' share of its slots (with a gentle path's, whole plans at
    100-1000 points came within -1 to +2 %, in 1.4-2x the compute: bench_scale.py --path
    dense, 5555, bspl5j), a longer one by its own solver alone. With SLSQP beside SLP
    (_SLSQP_ON_DENSE_PATHS_BELOW) the subsamples of 460 and 520 points took 4.7-6.9 s
    instead of 1.5-1.7, and one whole plan was 9 % longer."""
    if problem.num_segments > COARSE_SEGMENTS:
        return optimize_timing(problem, solver=_default_solver(problem))
    return optimize_timing(problem, solver=partial(solve_slsqp, per_variable=SLOTS_PER_VARIABLE))


def plan_min_time(positions, limits: Limits, method: str = "5455",
                  start: BoundaryState = BoundaryState(), end: BoundaryState = BoundaryState(),
                  cost: str = "time", *, initial_durations: np.ndarray | None = None,
                  progress=None, max_compute_time: float | None = None,
                  **cost_options) -> Plan:
    """The timing of ``method`` through ``positions`` that minimizes ``cost`` within ``limits``.

    positions: (N, J) or (N,) via points. ``cost``: "time" (Σh), "time_jerk"
    (time_weight·Σh + jerk_weight·∫‖jerk‖² dt) or "time_energy" (acceleration instead of
    jerk, weight ``energy_weight``); weights default to 1. ``initial_durations`` (N-1,)
    positive seconds, optional: a timing to start from as well (e.g. the running plan's
    remaining one when splicing); if it is within the limits (up to round-off,
    GIVEN_TIMING_TOLERANCE, then moved exactly onto them) the plan is never worse by
    ``cost``, otherwise it is ignored. A joint displacement below ``motion_tolerance``
    counts as no motion. The returned trajectory's exact peaks are within the limits.

    ``progress``: called with a ``Progress`` (iteration, objective, violation, elapsed)
    after every solver iteration; returning True abandons the plan. ``max_compute_time``
    (s): past it the plan is abandoned at the next evaluation. Either raises
    PlanningAbandoned (a PlanningError naming ``progress`` or ``max_compute_time``).
    Raises PlanningError for bad input (also, up front, for a plan that would need more
    than PLANNING_MEMORY_BOUND) and InfeasibleError, naming the joint and the quantity,
    when no timing satisfies the limits.
    """
    clock = time.perf_counter()
    spec = get_method(method)
    points = check_points(positions)
    if not isinstance(limits, Limits):
        raise PlanningError(f"limits: must be a Limits, got {type(limits).__name__}")
    table = limits.per_joint(points.shape[1])
    start_state, end_state = boundary_derivatives(spec, points.shape[1], start, end)
    objective = make_cost(cost, cost_options)
    initial = None if initial_durations is None else \
        as_durations(initial_durations, len(points) - 1, "initial_durations")
    check_boundary_feasible(start_state, end_state, table)
    check_planning_range(points, table)
    problem = TimingProblem(spec, points, table, start_state, end_state, objective,
                            watch=Watch(progress, max_compute_time))
    if max_compute_time is not None and not max_compute_time > 0:
        raise PlanningError(f"max_compute_time: must be a positive number of seconds, got "
                            f"{max_compute_time!r}")
    check_memory(problem)
    with single_blas_thread():
        if problem.at_rest and not displacements(points, table).any():
            point = TimingPoint(problem, np.full(problem.num_segments, TRIVIAL_SEGMENT_DURATION))
            # round-off motion between equal points can still exceed a tiny limit
            point = feasible_step(point) or point
            iterations, status = 0, PlanStatus.TRIVIAL
        else:
            point, iterations, converged = optimize_timing(problem, initial=initial)
            status = PlanStatus.OPTIMAL if converged else PlanStatus.NOT_CONVERGED
    trajectory = point.trajectory()
    return Plan(trajectory=trajectory, durations=trajectory.durations,
                duration=trajectory.duration, iterations=iterations,
                compute_seconds=time.perf_counter() - clock, status=status,
                method=spec.name, cost=objective.name, objective=point.objective)
