"""``plan_min_time``: the fastest timing of a method's trajectory within per-joint limits.

The optimizer is SLSQP over ``x = log h`` (positivity for free), with one constraint per
(derivative order, piece, joint): ``peak / limit ≤ 1``, where the peak is the exact one
of ``Trajectory.piece_peaks``. In normalized time the peak sits at a fixed candidate
``s*`` (an end or a root of the next derivative), so by the envelope theorem

    d peak / d h = sign(f(s*)) · (∂f/∂ĉ · dĉ/dh)(s*) / h_p^m − m · peak / h_p · dh_p/dh

where ``∂f/∂ĉ · dĉ/dh`` comes from one adjoint solve per constraint with the same banded
factorization (``System.duration_gradients``). The measured advice of 5455-method.md is
followed: scaled objective, chord-length start scaled in closed form onto the limits,
one BLAS thread, several starts when the boundary state is not rest. On long sequences
SLSQP sees only the largest ratios (``_ConstraintSlots``): its QP grows as constraints ×
variables², and that subset gave the same optimum at a fraction of the cost.

From a moving boundary state (a splice) the feasible timings are a narrow set: the
segment next to the moving end fits only near the duration in which the imposed motion
reaches its via point. Starts scaled along the chord direction alone found no timing
for 3 % of the states taken from running plans (whose own remaining timing is feasible)
and a slower one than the running plan's for 5 % (of 564); fitting that segment's
duration first (``_boundary_starts``) found one at least as fast for all of them. A
caller's timing (``initial_durations``, e.g. the running plan's remaining one) is one
more start. Displacements below ``motion_tolerance`` count as no motion.
"""

from __future__ import annotations

import contextlib
import time
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
from scipy.optimize import minimize

from .assembly import COEFFICIENTS_PER_PIECE, FALLING, System
from .boundary import BoundaryState
from .costs import Cost, make_cost
from .errors import InfeasibleError, PlanningError
from .inputs import as_durations, check_planning_range
from .interpolation import boundary_derivatives, check_points
from .limits import QUANTITIES, Limits
from .methods import Method, get_method
from .peaks import piece_peaks
from .trajectory import Trajectory

# Accepted excess of an exact peak over its limit, relative: far below any physical
# meaning, far above the rounding of the peaks themselves.
FEASIBILITY_TOLERANCE = 1e-12
# The peak ratio of a timing too extreme to solve: far outside the limits, still finite.
_UNSOLVED_RATIO = 1e6
# A plan without motion is exact with any timing; this per-segment duration keeps
# every piece well defined for a streamer while costing nothing noticeable.
TRIVIAL_SEGMENT_DURATION = 1e-3
# Segments without displacement still need time (to turn around); their share of the
# chord-length start, relative to the median segment.
_IDLE_SEGMENT_SHARE = 0.25
# SLSQP stops when the scaled objective changes by less than this between iterations.
_FTOL = 1e-7
# Iteration cap: a fixed part plus a part per variable (converging runs took up to
# ~3.6 per variable on jerk-bound sequences; beyond the cap SLSQP only crawls along a
# switch of the binding peak, within ~1e-5 of its final value).
_BASE_ITERATIONS, _ITERATIONS_PER_VARIABLE = 100, 3
# From a start outside the limits, the runs that got inside took at most 38 iterations
# (p99 23, of 159 in scans of splices), while some hopeless ones ran to the full cap.
_INFEASIBLE_START_ITERATIONS = 50
# Factors scanned around the start when the boundary state is not rest (the feasible
# timings can form a window there).
_WINDOW_FACTORS = np.geomspace(1 / 50, 50, 41)
_DISTINCT_SCALE = 4     # scanned factors apart (a factor 2.2) for a second infeasible start
# The segment next to a moving end (see _boundary_starts): its duration scanned as these
# factors of its rest-scaled chord timing (down to where the imposed motion reaches a via
# point a few milliseconds ahead; a scan half as fine missed narrow dips), the first dip
# refined; the other segments then scaled by _FIT_FACTORS to the edge of the limits, or,
# when no factor fits, tried as they are and at _MOVING_SHARE of them.
_SEGMENT_FACTORS = np.geomspace(1e-4, 10, 71)
_DIP_POINTS, _DIP_LEVELS = 9, 7     # a dip's bracket (a factor 1.4) narrowed to ~2e-5
_FIT_FACTORS = np.geomspace(1 / 4, 16, 13)
_MOVING_SHARE = 0.5
# Window and fit edges: the gap between a feasible and an infeasible scanned factor
# narrowed by scans of _EDGE_POINTS, _EDGE_LEVELS times (to 1/512 of it).
_EDGE_POINTS, _EDGE_LEVELS = 9, 3
# Restoring a point SLSQP left a hair (at most _PROJECTION_REACH, relative) outside the
# limits: ratios above 1 - _NEAR_ACTIVE take part and end at 1 - _PROJECTION_MARGIN (the
# linearization error of such a step is far below the margin).
_NEAR_ACTIVE = 1e-6
_PROJECTION_MARGIN = 1e-10
_PROJECTION_STEPS = 3
_PROJECTION_REACH = 1e-3
_PROJECTION_MAX_STEP = 0.1      # in log duration: beyond it the step is no longer a hair
# A displacement a joint covers at its limits within this time counts as no motion
# (see motion_tolerance).
NEGLIGIBLE_MOTION_TIME = 1e-9   # s
_ORDERS = np.arange(1, 4)
# How far (as a factor) SLSQP may move a duration from its start when the ends move.
_LOG_BOUND = np.log(1e3)
# On long sequences SLSQP sees only this many of the largest peak ratios (see
# _ConstraintSlots): per duration variable, and at least.
_SLOTS_PER_VARIABLE = 1.5
_MIN_SLOTS = 60


@dataclass(frozen=True)
class Plan:
    """A planned trajectory and how the planner got there.

    ``status``: "optimal" (SLSQP converged), "not_converged" (stopped early; the plan is
    still within the limits), or "trivial" (no motion: any timing is exact).
    ``cost`` is the cost's name and ``objective`` its value at ``durations``.
    """

    trajectory: Trajectory
    durations: np.ndarray       # (N-1,) seconds
    total_time: float
    iterations: int
    compute_seconds: float
    status: str
    method: str
    cost: str
    objective: float


def single_blas_thread():
    """A context limiting BLAS to one thread when threadpoolctl is installed.

    Planning is small dense algebra, where threads cost more than they give (5455-method.md).
    """
    controller = _blas_controller()
    return controller.limit(limits=1, user_api="blas") if controller else contextlib.nullcontext()


@lru_cache(maxsize=1)
def _blas_controller():
    # Building the controller scans the loaded libraries (milliseconds): do it once.
    try:
        from threadpoolctl import ThreadpoolController
    except ImportError:
        return None
    return ThreadpoolController()


def solve_timing(problem: "TimingProblem", durations: np.ndarray, start: np.ndarray,
                 end: np.ndarray) -> tuple[System, np.ndarray] | None:
    """The factored system and the coefficients (P, 6, J) of one timing, or None when it
    is too extreme to solve (a wild trial step may overflow), which counts as far outside
    the limits."""
    try:
        with np.errstate(all="ignore"):
            system = System(problem.layout, durations)
            coefficients = system.solve(problem.points, start, end)
    except PlanningError:
        return None
    return (system, coefficients) if np.all(np.isfinite(coefficients)) else None


def scan_ratios(problem: "TimingProblem", timings: np.ndarray) -> np.ndarray:
    """(K, 3, P, J) exact peak / limit ratios of K timings (K, S) with the problem's own
    boundary state, through one piece_peaks call (its per-call overhead, not the
    arithmetic, dominates at planner sizes: a scan costs ~5x less than point by point)."""
    layout = problem.layout
    pieces, joints = layout.num_pieces, problem.num_joints
    solved = [solve_timing(problem, durations, problem.start, problem.end)
              for durations in timings]
    ok = np.array([entry is not None for entry in solved])
    ratios = np.full((len(timings), 3, pieces, joints), _UNSOLVED_RATIO)
    if ok.any():
        values, _ = piece_peaks(np.concatenate([entry[1] for entry in solved if entry]),
                                (timings[ok][:, layout.segment] * layout.fraction).ravel())
        ratios[ok] = np.moveaxis(values.reshape(3, -1, pieces, joints), 1, 0) \
            / problem.limits[:, None, :]
    return ratios


class TimingPoint:
    """The trajectory of one timing and what the optimizer needs of it, computed once.

    ``ratios`` (3, P, J): exact peak / limit of velocity, acceleration, jerk per piece and
    joint; constraint ids index ``ratios.ravel()``. ``state`` is the cycle state (3, J)
    when the problem optimizes it, else None.
    """

    def __init__(self, problem: "TimingProblem", durations: np.ndarray,
                 state: np.ndarray | None = None):
        self.problem = problem
        self.durations = durations
        self.state = state
        self.start, self.end = (problem.start, problem.end) if state is None else (state, state)
        layout = problem.layout
        self.piece_durations = durations[layout.segment] * layout.fraction
        shape = (3, layout.num_pieces, problem.num_joints)
        solved = solve_timing(problem, durations, self.start, self.end)
        if solved is not None:
            self.system, self.coefficients = solved
            values, self.locations = piece_peaks(self.coefficients, self.piece_durations)
            self.ratios = values / problem.limits[:, None, :]
        else:
            self.system = None
            self.coefficients = np.zeros((layout.num_pieces, COEFFICIENTS_PER_PIECE,
                                          problem.num_joints))
            self.ratios, self.locations = np.full(shape, _UNSOLVED_RATIO), np.zeros(shape)
        self.max_ratio = float(self.ratios.max())
        self.constraint_ids: np.ndarray | None = None    # set by the optimizer's slots
        self._jacobians: tuple | None = None

    @property
    def feasible(self) -> bool:
        return self.max_ratio <= 1 + FEASIBILITY_TOLERANCE

    def trajectory(self) -> Trajectory:
        return Trajectory(self.problem.method.name, self.problem.layout, self.durations,
                          self.coefficients)

    @cached_property
    def objective(self) -> float:
        return self.problem.cost.value(self.coefficients, self.piece_durations)

    def _peak_basis(self, ids: np.ndarray) -> np.ndarray:
        """(C, 6): d ratio / d ĉ of the peak's piece and joint, at the peak's fixed
        normalized location (envelope theorem)."""
        order, _, _ = np.unravel_index(ids, self.ratios.shape)
        piece, joint = self.piece_joint(ids)
        location = self.locations.ravel()[ids]
        powers = np.arange(COEFFICIENTS_PER_PIECE) - (order + 1)[:, None]    # i - m
        basis = np.where(powers >= 0, FALLING[order + 1] * location[:, None]
                         ** np.maximum(powers, 0), 0.0)
        value = np.einsum("ci,ci->c", basis, self.coefficients[piece, :, joint])
        scale = np.sign(value) / (self.piece_durations[piece] ** (order + 1)
                                  * self.problem.limits[order, joint])
        return basis * scale[:, None]

    def piece_joint(self, ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        _, piece, joint = np.unravel_index(ids, self.ratios.shape)
        return piece, joint

    def jacobians(self, ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """d ratio[ids] / d durations (C, S) and d cost / d durations (S,), from one
        adjoint solve (``System.duration_gradients``)."""
        if self._jacobians is not None and np.array_equal(self._jacobians[0], ids):
            return self._jacobians[1:]
        problem, layout = self.problem, self.problem.layout
        pieces, joints = layout.num_pieces, problem.num_joints
        piece, joint = self.piece_joint(ids)
        basis = self._peak_basis(ids)
        cotangents = np.zeros((len(ids), pieces, COEFFICIENTS_PER_PIECE))
        cotangents[np.arange(len(ids)), piece] = basis
        functional_joints = joint
        cost_cotangent = problem.cost.coefficient_gradient(self.coefficients, self.piece_durations)
        if cost_cotangent is not None:      # one more functional per joint: the cost's
            cotangents = np.concatenate([cotangents, np.moveaxis(cost_cotangent, 2, 0)])
            functional_joints = np.concatenate([joint, np.arange(joints)])
        if self.system is None:
            gradients = np.zeros((len(functional_joints), problem.num_segments))
        else:
            gradients = self.system.duration_gradients(self.coefficients, self.start, self.end,
                                                       cotangents, functional_joints)
        # the explicit powers of h: 1/h_p^m of a physical peak, the cost's own terms
        order = np.unravel_index(ids, self.ratios.shape)[0] + 1
        rows = gradients[:len(ids)]
        rows[np.arange(len(ids)), layout.segment[piece]] -= (
            order * self.ratios.ravel()[ids] / self.piece_durations[piece] * layout.fraction[piece])
        explicit = problem.cost.piece_gradient(self.coefficients, self.piece_durations)
        objective = np.bincount(layout.segment, explicit * layout.fraction, problem.num_segments)
        if cost_cotangent is not None:
            objective += gradients[len(ids):].sum(axis=0)
        self._jacobians = (ids.copy(), rows, objective)
        return rows, objective

    def ratio_state_jacobian(self, ids: np.ndarray) -> np.ndarray:
        """d ratio[ids] / d cycle state of the constraint's own joint, (C, 3) by order."""
        # Coefficients are linear in the imposed derivatives and independent across joints:
        # the response to a unit start and end derivative is one (P, 6) column per order.
        if self.system is None:
            return np.zeros((len(ids), 3))
        zeros = np.zeros((self.problem.num_points, 3))
        unit, none = np.eye(3), np.zeros((3, 3))
        response = self.system.solve(zeros, unit, none) + self.system.solve(zeros, none, unit)
        piece, _ = self.piece_joint(ids)
        return np.einsum("ci,cik->ck", self._peak_basis(ids), response[piece])


class TimingProblem:
    """Via points, limits and boundary state of one planning problem.

    Variables ``z``: log segment durations (S,), followed, when ``free_cycle_state``,
    by the cycle state (start = end) as fractions of the limits, (3·J,) order-major,
    each within ±``state_bound``.
    """

    def __init__(self, method: Method, points: np.ndarray, limits: np.ndarray,
                 start: np.ndarray, end: np.ndarray, cost: Cost,
                 free_cycle_state: bool = False, state_bound: float = 1.0):
        self.method = method
        self.points = points
        self.num_points, self.num_joints = points.shape
        self.num_segments = self.num_points - 1
        self.layout = method.layout(self.num_segments)
        self.num_constraints = 3 * self.layout.num_pieces * self.num_joints
        self.limits = limits            # (3, J)
        self.start, self.end = start, end
        self.cost = cost
        self.free_cycle_state = free_cycle_state
        self.state_bound = state_bound
        self.at_rest = not free_cycle_state and not (np.any(start) or np.any(end))

    def variables(self, point: TimingPoint) -> np.ndarray:
        z = np.log(point.durations)
        if self.free_cycle_state:
            z = np.concatenate([z, (point.state / self.limits).ravel()])
        return z

    def point(self, z: np.ndarray) -> TimingPoint:
        state = (z[self.num_segments:].reshape(3, -1) * self.limits
                 if self.free_cycle_state else None)
        return TimingPoint(self, np.exp(z[:self.num_segments]), state)

    def bounds(self, start: TimingPoint) -> list | None:
        """SLSQP bounds: the state bound; log durations within ±_LOG_BOUND of the start
        only if the boundary is not at rest, where SLSQP otherwise tries steps that
        overflow. From rest they never bound in the benchmark, and their QP rows (two per
        variable) made 200-point plans 1.6x slower."""
        if self.at_rest:
            return None
        log = np.log(start.durations)
        bounds = list(zip(log - _LOG_BOUND, log + _LOG_BOUND))
        if self.free_cycle_state:
            bounds += [(-self.state_bound, self.state_bound)] * (3 * self.num_joints)
        return bounds

    def objective_gradient(self, point: TimingPoint, ids: np.ndarray) -> np.ndarray:
        gradient = point.jacobians(ids)[1] * point.durations
        if self.free_cycle_state:
            gradient = np.concatenate([gradient, np.zeros(3 * self.num_joints)])
        return gradient

    def constraint_jacobian(self, point: TimingPoint, ids: np.ndarray) -> np.ndarray:
        """(C, len(z)): d ratio[ids] / d z."""
        by_duration = point.jacobians(ids)[0] * point.durations
        if not self.free_cycle_state:
            return by_duration
        # a ratio depends on its own joint's state only
        joint = point.piece_joint(ids)[1]
        by_state = np.zeros((len(ids), 3, self.num_joints))
        by_state[np.arange(len(ids)), :, joint] = (point.ratio_state_jacobian(ids)
                                                   * self.limits.T[joint])
        return np.hstack([by_duration, by_state.reshape(len(ids), -1)])


class _ConstraintSlots:
    """Which peak constraints SLSQP sees: all, or on long sequences the ``size`` largest
    ratios of the current point.

    SLSQP needs a fixed number of constraints; "the k-th largest ratio ≤ 1" for every slot
    is the same feasible set as all ratios ≤ 1, at a fraction of the QP's size (it grows
    as constraints × variables²) and of the adjoint solves. A constraint keeps its slot
    while it stays among the largest, so the multipliers SLSQP carries stay attached to
    the same constraint; only near-inactive slots change hands.
    """

    def __init__(self, problem: TimingProblem):
        total = problem.num_constraints
        self.size = max(_MIN_SLOTS, int(_SLOTS_PER_VARIABLE * problem.num_segments))
        # slots pay off only where they leave out most constraints
        self.ids = None if 2 * self.size >= total else np.zeros(0, dtype=int)
        self.all = np.arange(total)

    def of(self, point: TimingPoint) -> np.ndarray:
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


@dataclass
class _Run:
    point: TimingPoint                  # where SLSQP stopped, maybe a hair outside the limits
    best_feasible: TimingPoint | None   # the lowest-cost evaluated point within them
    iterations: int
    converged: bool


def _iteration_cap(start: TimingPoint, num_variables: int) -> int:
    cap = _BASE_ITERATIONS + _ITERATIONS_PER_VARIABLE * num_variables
    return cap if start.feasible else min(cap, _INFEASIBLE_START_ITERATIONS)


def solve_slsqp(problem: TimingProblem, start: TimingPoint) -> _Run:
    """SLSQP from ``start``, keeping the best feasible point it evaluated on the way."""
    scale = start.objective
    slots = _ConstraintSlots(problem)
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
        return problem.objective_gradient(point, slots.of(point)) / scale

    def constraints(z):
        point = visit(z)
        return 1.0 - point.ratios.ravel()[slots.of(point)]

    def constraint_jacobian(z):
        point = visit(z)
        return -problem.constraint_jacobian(point, slots.of(point))

    z0 = problem.variables(start)
    result = minimize(objective, z0, jac=objective_gradient,
                      method="SLSQP", bounds=problem.bounds(start),
                      constraints={"type": "ineq", "fun": constraints,
                                   "jac": constraint_jacobian},
                      options={"maxiter": _iteration_cap(start, len(z0)),
                               "ftol": _FTOL})
    return _Run(visit(result.x), best[0] if best else None, int(result.nit),
                bool(result.success))


def motion_tolerance(limits: np.ndarray) -> np.ndarray:
    """(J,) the largest displacement of a joint that counts as no motion: what the joint
    covers at its limits within NEGLIGIBLE_MOTION_TIME, min(V·τ, A·τ², J·τ³).

    Why a tolerance: planned as motion, a displacement d takes about (d/J)^(1/3), e.g.
    1e-104 s for d = 2.2e-313, and its peaks come from subnormal numbers that have lost
    their precision (such a request once came back as a 4.4e60 s "optimal" plan). Below
    the tolerance a joint could not move measurably in any controller period; the
    trajectory still passes through the given points exactly (nothing is clamped).
    """
    return np.min(limits * NEGLIGIBLE_MOTION_TIME ** _ORDERS[:, None], axis=0)


def displacements(points: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """(S, J) |displacement| of each segment and joint, 0 where it is no motion."""
    distance = np.abs(np.diff(points, axis=0))
    return np.where(distance > motion_tolerance(limits), distance, 0.0)


def chord_timing(points: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """(S,) relative segment durations: per segment, the slowest joint's rough time to
    cover its displacement alone at each limit; idle segments get a share of the median."""
    distance = displacements(points, limits)                         # (S, J)
    rough = np.maximum.reduce([distance / limits[0], np.sqrt(distance / limits[1]),
                               np.cbrt(distance / limits[2])]).max(axis=1)
    moving = rough[rough > 0]
    if not len(moving):
        return np.ones(len(rough))
    return np.maximum(rough, _IDLE_SEGMENT_SHARE * np.median(moving))


def rest_scale(ratios: np.ndarray) -> float:
    """The uniform duration factor that puts a rest-to-rest trajectory exactly on its
    tightest limit: velocity scales as 1/s, acceleration 1/s², jerk 1/s³.
    ``ratios`` (3, ...) peak/limit per order."""
    tightest = ratios.reshape(3, -1).max(axis=1)
    return float(max(tightest[0], np.sqrt(tightest[1]), np.cbrt(tightest[2])))


def scaled(point: TimingPoint, factor: float) -> TimingPoint:
    """The point with every duration times ``factor``; a free cycle state is scaled along
    (velocity / s, acceleration / s², jerk / s³), which leaves the normalized
    coefficients unchanged, as rest does."""
    state = None if point.state is None else point.state / factor ** _ORDERS[:, None]
    return TimingPoint(point.problem, point.durations * factor, state)


def boundary_time_scale(start: np.ndarray, end: np.ndarray, limits: np.ndarray) -> float:
    """A time over which the imposed boundary derivatives alone could be brought to rest."""
    states = np.abs(np.concatenate([start, end], axis=1))
    twice = np.concatenate([limits, limits], axis=1)
    return float(np.max([states[0] / twice[1], np.sqrt(states[0] / twice[2]),
                         states[1] / twice[2]]))


def check_boundary_feasible(start: np.ndarray, end: np.ndarray, limits: np.ndarray) -> None:
    """InfeasibleError when an imposed end state already breaks, or must break, a limit.

    The end is checked as the start of the time-reversed motion (velocity and jerk change
    sign). Beyond the plain bounds: a velocity moving towards its limit with acceleration
    a overshoots by at least a²/(2·J) however the jerk is shaped, and a derivative sitting
    exactly on its limit while the next one pushes outwards leaves it immediately.
    """
    for field, shown in (("start", start), ("end", end)):
        state = shown if field == "start" else shown * np.array([[-1.0], [1.0], [-1.0]])
        for order, name in enumerate(QUANTITIES):
            for joint in np.flatnonzero(np.abs(state[order]) > limits[order]):
                raise InfeasibleError(
                    f"{field}.{name}: joint {joint} is {shown[order, joint]:g}, above its "
                    f"{name} limit {limits[order, joint]:g}")
        velocity, acceleration, jerk = state
        towards = np.sign(velocity) * acceleration
        reach = np.abs(velocity) + np.where(towards > 0, acceleration ** 2 / (2 * limits[2]), 0)
        for joint in np.flatnonzero(reach > limits[0] * (1 + FEASIBILITY_TOLERANCE)):
            raise InfeasibleError(
                f"{field}: joint {joint}'s velocity {shown[0, joint]:g} and acceleration "
                f"{shown[1, joint]:g} overshoot its velocity limit {limits[0, joint]:g}: "
                f"even at the jerk limit {limits[2, joint]:g} the velocity reaches "
                f"{reach[joint]:g}")
        # (a velocity on its limit with an acceleration pushing out overshoots above)
        pushed = [(0, (acceleration == 0) & (np.sign(velocity) * jerk > 0)),
                  (1, np.sign(acceleration) * jerk > 0)]
        for order, push in pushed:
            for joint in np.flatnonzero((np.abs(state[order]) >= limits[order]) & push):
                raise InfeasibleError(
                    f"{field}.jerk: joint {joint}'s {QUANTITIES[order]} is at its limit "
                    f"{limits[order, joint]:g} and its jerk pushes it past the limit")


def _feasible_step(point: TimingPoint) -> TimingPoint | None:
    """A feasible point close to a (slightly) infeasible one, or None.

    From rest to rest, or with a free cycle state scaled along, uniform time scaling is
    closed form. An imposed boundary state does not scale, and next to it a duration
    often fits only within a narrow band (``_boundary_starts``), so there a Newton step
    puts the nearly active peak ratios just inside the limits instead.
    """
    if point.feasible:
        return point
    problem = point.problem
    if not (problem.at_rest or problem.free_cycle_state):
        return _projected(point)
    factor = rest_scale(point.ratios)
    for _ in range(4):      # a few ulps more if rounding left the peak a hair above
        candidate = scaled(point, factor)
        if candidate.feasible:
            return candidate
        factor *= 1 + 1e-12
    return None


def _projected(point: TimingPoint) -> TimingPoint | None:
    """The least change of the variables that sets every ratio above 1 − _NEAR_ACTIVE to
    1 − _PROJECTION_MARGIN, linearized, repeated a few times; None if still outside or
    too far outside for a linear step."""
    problem = point.problem
    for _ in range(_PROJECTION_STEPS):
        if point.max_ratio > 1 + _PROJECTION_REACH:    # not a hair: no linear step
            return None
        ratios = point.ratios.ravel()
        ids = np.flatnonzero(ratios > 1 - _NEAR_ACTIVE)
        target = np.minimum(ratios[ids], 1 - _PROJECTION_MARGIN)
        step = np.linalg.lstsq(problem.constraint_jacobian(point, ids), target - ratios[ids],
                               rcond=None)[0]
        if not np.all(np.abs(step) <= _PROJECTION_MAX_STEP):    # a degenerate linearization
            return None
        point = problem.point(problem.variables(point) + step)
        if point.feasible:
            return point
    return None


def _starts(problem: TimingProblem, shape: TimingPoint, initial: TimingPoint | None = None
            ) -> tuple[list[TimingPoint], TimingPoint]:
    """Starting points, and the least-violating point seen (for error messages).

    From rest (and for a free cycle state, which starts at rest): the chord timing scaled
    onto the limits (feasible, one limit binding). With an imposed moving state the
    feasible timings form a narrow, oddly shaped set, possibly with several local minima;
    two kinds of start look for it (``_window_starts``, ``_boundary_starts``).
    ``initial`` (the caller's timing) is one more start when it is feasible.
    """
    at_rest = np.zeros_like(problem.limits)     # the closed form's reference
    reference = rest_scale(TimingPoint(problem, shape.durations, at_rest).ratios)
    if problem.at_rest or problem.free_cycle_state:
        starts = [scaled(shape, reference)]
        least = starts[0]
    else:
        if not displacements(problem.points, problem.limits).any():
            # no motion: only the boundary state sets the time scale
            reference = boundary_time_scale(problem.start, problem.end, problem.limits) \
                / shape.durations.mean()
        starts, least = _window_starts(shape, reference)
        boundary = _boundary_starts(scaled(shape, reference))
        starts += boundary
        least = min([least, *boundary], key=lambda p: p.max_ratio)
    if initial is not None and initial.feasible:
        starts.append(initial)
    return starts, least


def _window_starts(shape: TimingPoint, reference: float) -> tuple[list[TimingPoint],
                                                                  TimingPoint]:
    """Starts along the chord direction, and the least-violating of its scanned factors.

    The feasible factors form a window, which may hold more than one local minimum: start
    at its lower edge, at its (geometric) middle, and at the scanned factor farthest
    inside the limits when that is another point.
    """
    problem = shape.problem

    def timings(log_factors: np.ndarray) -> np.ndarray:
        return shape.durations * np.exp(log_factors)[:, None]

    def point(log_factor: float) -> TimingPoint:
        return TimingPoint(problem, timings(np.array([log_factor]))[0])

    logs = np.log(reference * _WINDOW_FACTORS)
    worst = scan_ratios(problem, timings(logs)).max(axis=(1, 2, 3))
    closest = int(np.argmin(worst))
    least = point(logs[closest])
    feasible = worst <= 1 + FEASIBILITY_TOLERANCE
    if not feasible.any():
        # SLSQP may still find a way in: from the closest factor, and from the closest
        # one on a clearly different time scale
        far = np.abs(np.arange(len(worst)) - closest) >= _DISTINCT_SCALE
        return [least, point(logs[int(np.argmin(np.where(far, worst, np.inf)))])], least
    first = int(np.argmax(feasible))
    last = first + int(np.argmin(np.append(feasible[first:], False))) - 1
    lower = _edge(problem, timings, logs, first, first - 1)
    upper = _edge(problem, timings, logs, last, last + 1)
    starts = [point(lower), point(0.5 * (lower + upper))]
    return starts + ([least] if closest != first else []), least


def _edge(problem: TimingProblem, timings, logs: np.ndarray, inside: int, outside: int
          ) -> float:
    """The log factor at the edge of the limits between a feasible scanned one
    (``inside``) and its infeasible neighbour, within 1/(_EDGE_POINTS - 1)^_EDGE_LEVELS of
    their gap; the scanned one at the scan's end. ``timings`` maps log factors (K,) to
    durations (K, S)."""
    if not 0 <= outside < len(logs):
        return float(logs[inside])
    good, bad = logs[inside], logs[outside]
    for _ in range(_EDGE_LEVELS):
        trial = np.linspace(bad, good, _EDGE_POINTS)[1:-1]
        within = scan_ratios(problem, timings(trial)).max(axis=(1, 2, 3)) \
            <= 1 + FEASIBILITY_TOLERANCE
        if within.any():
            # the feasible trial nearest the infeasible side
            nearest = int(np.argmax(within))
            good, bad = trial[nearest], (trial[nearest - 1] if nearest else bad)
        else:
            bad = trial[-1]
    return float(good)


def _boundary_starts(base: TimingPoint) -> list[TimingPoint]:
    """Starts whose segment next to each moving end fits the imposed state.

    That segment's polynomial starts (or ends) with the imposed derivatives, so its peaks
    stay bounded only for durations near where the imposed motion alone would reach the
    next via point: a dip, often narrower than a few per cent, in the segment's peak
    ratio over its duration (later dips are motions that overshoot and turn around, the
    window starts' domain). A uniform factor rarely hits it. From the rest-scaled chord
    timing ``base``: fit that duration alone (``_segment_dip``), then scale the other
    segments to fit the limits (``_fit_others``).
    """
    problem = base.problem
    count = problem.num_segments
    moving = sorted({k for k, state in ((0, problem.start), (count - 1, problem.end))
                     if np.any(state)})
    durations = base.durations
    for segment in moving:
        durations = _segment_dip(problem, durations, segment)
    if len(moving) == 2:
        # the first fit assumed the end segment's base duration, and both shape the via
        # points between them: fit the start segment again to the end segment's choice
        durations = _segment_dip(problem, durations, moving[0])
    return _fit_others(problem, durations, ~np.isin(np.arange(count), moving))


def _segment_dip(problem: TimingProblem, durations: np.ndarray, segment: int
                 ) -> np.ndarray:
    """A copy of ``durations`` (S,) with ``segment``'s duration at the first (shortest)
    local minimum of that segment's own peak ratio on a log scan, refined on finer scans
    of its bracket."""
    pieces = problem.layout.segment == segment

    def worst(logs: np.ndarray) -> np.ndarray:
        trial = np.repeat(durations[None], len(logs), axis=0)
        trial[:, segment] = np.exp(logs)
        return scan_ratios(problem, trial)[:, :, pieces].max(axis=(1, 2, 3))

    logs = np.log(durations[segment] * _SEGMENT_FACTORS)
    values = worst(logs)
    padded = np.concatenate([[np.inf], values, [np.inf]])
    # the first point that neither neighbour undercuts (the first of a plateau)
    dips = np.flatnonzero((padded[1:-1] < padded[:-2]) & (padded[1:-1] <= padded[2:]))
    dip = int(dips[0]) if len(dips) else int(np.argmin(values))
    low, high = logs[max(dip - 1, 0)], logs[min(dip + 1, len(logs) - 1)]
    for _ in range(_DIP_LEVELS):
        trial = np.linspace(low, high, _DIP_POINTS)
        best = int(np.argmin(worst(trial)))
        low, high = trial[max(best - 1, 0)], trial[min(best + 1, _DIP_POINTS - 1)]
    fitted = durations.copy()
    fitted[segment] = np.exp(trial[best])
    return fitted


def _fit_others(problem: TimingProblem, durations: np.ndarray, others: np.ndarray
                ) -> list[TimingPoint]:
    """Starts from ``durations`` (S,): the segments where ``others`` is True scaled by the
    smallest factor of a scan, refined to the edge, that keeps every peak within the
    limits. If no factor does, two: ``durations`` as they are, and with those segments
    scaled by _MOVING_SHARE (a joint already moving covers them faster than the
    rest-scaled chord timing assumes; the least-violating factor, in contrast, tended to
    lie in a slower basin).
    """
    point = TimingPoint(problem, durations)
    if not others.any() or point.feasible:
        return [point]

    def timings(log_factors: np.ndarray) -> np.ndarray:
        return np.where(others, durations * np.exp(log_factors)[:, None], durations)

    logs = np.log(_FIT_FACTORS)
    feasible = scan_ratios(problem, timings(logs)).max(axis=(1, 2, 3)) \
        <= 1 + FEASIBILITY_TOLERANCE
    if not feasible.any():
        return [point, TimingPoint(problem, timings(np.log([_MOVING_SHARE]))[0])]
    first = int(np.argmax(feasible))
    return [TimingPoint(problem, timings(np.array([_edge(problem, timings, logs, first,
                                                         first - 1)]))[0])]


def infeasible_message(point: TimingPoint, context: str) -> str:
    order, _, joint = np.unravel_index(np.argmax(point.ratios), point.ratios.shape)
    name = QUANTITIES[order]
    limit = point.problem.limits[order, joint]
    reached = point.ratios[order, :, joint].max() * limit
    given = "" if point.problem.at_rest else " with this start and end state"
    return (f"{context}: no timing{given} keeps joint {joint}'s {name} within its limit "
            f"{limit:g} (the closest timing found reaches {reached:g})")


def optimize_timing(problem: TimingProblem, context: str = "limits",
                    initial: np.ndarray | None = None) -> tuple[TimingPoint, int, bool]:
    """The best feasible point over all starts: (point, SLSQP iterations, converged).

    ``initial`` (S,): durations to start from as well, if they are feasible; the result
    is then never worse by the cost than they are.
    """
    # a free cycle state starts at rest
    state = np.zeros_like(problem.limits) if problem.free_cycle_state else None
    shape = TimingPoint(problem, chord_timing(problem.points, problem.limits), state)
    starts, least = _starts(problem, shape,
                            None if initial is None else TimingPoint(problem, initial, state))
    found, iterations = [], 0
    for start in starts:
        run = solve_slsqp(problem, start)
        iterations += run.iterations
        least = min([least, run.point], key=lambda p: p.max_ratio)
        # SLSQP may stop a hair outside the limits: step back inside, or fall back on
        # the best feasible point it evaluated (the start itself, at worst)
        candidates = [p for p in (_feasible_step(run.point), run.best_feasible) if p]
        if candidates:
            found.append((min(candidates, key=lambda p: p.objective), run.converged))
    if not found:
        raise InfeasibleError(infeasible_message(least, context))
    point, converged = min(found, key=lambda pair: pair[0].objective)
    return point, iterations, converged


def plan_min_time(positions, limits: Limits, method: str = "5455",
                  start: BoundaryState = BoundaryState(), end: BoundaryState = BoundaryState(),
                  cost: str = "time", *, initial_durations: np.ndarray | None = None,
                  **cost_options) -> Plan:
    """The timing of ``method`` through ``positions`` that minimizes ``cost`` within ``limits``.

    positions: (N, J) or (N,) via points. ``cost``: "time" (Σh), "time_jerk"
    (time_weight·Σh + jerk_weight·∫‖jerk‖² dt) or "time_energy" (acceleration instead of
    jerk, weight ``energy_weight``); weights default to 1. ``initial_durations`` (N-1,)
    positive seconds, optional: a timing to start from as well (e.g. the running plan's
    remaining one when splicing); if it is within the limits the plan is never worse by
    ``cost``, otherwise it is ignored. A joint displacement below ``motion_tolerance``
    counts as no motion. The returned trajectory's exact peaks are within the limits.
    Raises PlanningError for bad input and InfeasibleError, naming the joint and the
    quantity, when no timing satisfies the limits.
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
    problem = TimingProblem(spec, points, table, start_state, end_state, objective)
    with single_blas_thread():
        if problem.at_rest and not displacements(points, table).any():
            point = TimingPoint(problem, np.full(problem.num_segments, TRIVIAL_SEGMENT_DURATION))
            iterations, status = 0, "trivial"
        else:
            point, iterations, converged = optimize_timing(problem, initial=initial)
            status = "optimal" if converged else "not_converged"
    trajectory = point.trajectory()
    return Plan(trajectory=trajectory, durations=trajectory.durations,
                total_time=trajectory.duration, iterations=iterations,
                compute_seconds=time.perf_counter() - clock, status=status,
                method=spec.name, cost=objective.name, objective=point.objective)
