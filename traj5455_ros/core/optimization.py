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
"""

from __future__ import annotations

import contextlib
import time
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
from scipy.optimize import minimize

from .assembly import FALLING, W, System
from .boundary import BoundaryState
from .costs import Cost, make_cost
from .errors import InfeasibleError, PlanningError
from .interpolation import boundary_derivatives, check_points
from .limits import QUANTITIES, Limits
from .methods import Method, get_method
from .peaks import piece_peaks
from .trajectory import Trajectory

# Accepted excess of an exact peak over its limit, relative: far below any physical
# meaning, far above the rounding of the peaks themselves.
FEASIBILITY_TOLERANCE = 1e-12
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
# Factors scanned around the start when the boundary state is not rest (the feasible
# timings can form a window there).
_WINDOW_FACTORS = np.geomspace(1 / 50, 50, 41)
_DISTINCT_SCALE = 4     # scanned factors apart (a factor 2.2) for a second infeasible start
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
        try:
            with np.errstate(all="ignore"):     # a wild trial step may overflow: see below
                self.system = System(layout, durations)
                self.coefficients = self.system.solve(problem.points, self.start, self.end)
            solved = np.all(np.isfinite(self.coefficients))
        except PlanningError:
            solved = False
        if solved:
            values, self.locations = piece_peaks(self.coefficients, self.piece_durations)
            self.ratios = values / problem.limits[:, None, :]
        else:
            # a timing too extreme to solve counts as far outside the limits
            self.system = None
            self.coefficients = np.zeros((layout.num_pieces, W, problem.num_joints))
            self.ratios, self.locations = np.full(shape, 1e6), np.zeros(shape)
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
        """(C, W): d ratio / d ĉ of the peak's piece and joint, at the peak's fixed
        normalized location (envelope theorem)."""
        order, _, _ = np.unravel_index(ids, self.ratios.shape)
        piece, joint = self.piece_joint(ids)
        location = self.locations.ravel()[ids]
        powers = np.arange(W) - (order + 1)[:, None]                      # i - m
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
        cotangents = np.zeros((len(ids), pieces, W))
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
        # the response to a unit start and end derivative is one (P, W) column per order.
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
                      options={"maxiter": _BASE_ITERATIONS + _ITERATIONS_PER_VARIABLE * len(z0),
                               "ftol": _FTOL})
    return _Run(visit(result.x), best[0] if best else None, int(result.nit),
                bool(result.success))


def chord_timing(points: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """(S,) relative segment durations: per segment, the slowest joint's rough time to
    cover its displacement alone at each limit; idle segments get a share of the median."""
    distance = np.abs(np.diff(points, axis=0))                       # (S, J)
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
    """A feasible point by uniform time scaling of a (slightly) infeasible one.

    From rest to rest, or with a free cycle state scaled along, the scaling is closed
    form. An imposed boundary state does not scale, so there nearby factors are tried on
    the true interpolant, the smallest change first.
    """
    if point.feasible:
        return point
    problem = point.problem
    if problem.at_rest or problem.free_cycle_state:
        factor = rest_scale(point.ratios)
        for _ in range(4):      # a few ulps more if rounding left the peak a hair above
            candidate = scaled(point, factor)
            if candidate.feasible:
                return candidate
            factor *= 1 + 1e-12
        return None
    previous = 0.0
    for step in np.geomspace(1e-10, 0.3, 24):
        for sign in (-1.0, 1.0):        # shorter first: the cheaper direction for time
            candidate = scaled(point, np.exp(sign * step))
            if candidate.feasible:
                return _bisect_scale(point, sign, previous, step, candidate)
        previous = step
    return None


def _bisect_scale(point: TimingPoint, sign: float, infeasible: float, feasible: float,
                  candidate: TimingPoint) -> TimingPoint:
    """The feasible scaling exp(sign·t) closest to the infeasible side, t in between."""
    for _ in range(30):
        middle = 0.5 * (infeasible + feasible)
        trial = scaled(point, np.exp(sign * middle))
        if trial.feasible:
            feasible, candidate = middle, trial
        else:
            infeasible = middle
        if feasible - infeasible <= 1e-3 * feasible:
            break
    return candidate


def _starts(problem: TimingProblem, shape: TimingPoint) -> tuple[list[TimingPoint], TimingPoint]:
    """Starting points, and the least-violating point seen (for error messages).

    From rest (and for a free cycle state, which starts at rest): the chord timing scaled
    onto the limits (feasible, one limit binding). Otherwise the feasible factors along the
    chord direction form a window, which may hold more than one local minimum: start at
    its lower edge, at its (geometric) middle, and at the scanned factor farthest inside
    the limits when that is another point.
    """
    at_rest = np.zeros_like(problem.limits)     # the closed form's reference
    reference = rest_scale(TimingPoint(problem, shape.durations, at_rest).ratios)
    if problem.at_rest or problem.free_cycle_state:
        start = scaled(shape, reference)
        return [start], start
    if reference == 0:      # no displacement: only the boundary state sets the time scale
        reference = boundary_time_scale(problem.start, problem.end, problem.limits) \
            / shape.durations.mean()
    log_factors = np.log(reference * _WINDOW_FACTORS)
    scanned = [scaled(shape, np.exp(f)) for f in log_factors]
    ratios = np.array([p.max_ratio for p in scanned])
    least = scanned[int(np.argmin(ratios))]
    feasible = ratios <= 1
    if not feasible.any():
        # SLSQP may still find a way in: from the closest factor, and from the closest
        # one on a clearly different time scale
        far = np.abs(np.arange(len(ratios)) - int(np.argmin(ratios))) >= _DISTINCT_SCALE
        return [least, scanned[int(np.argmin(np.where(far, ratios, np.inf)))]], least
    first = int(np.argmax(feasible))
    last = first + int(np.argmin(np.append(feasible[first:], False))) - 1
    lower = _window_edge(shape, log_factors, first, first - 1)
    upper = _window_edge(shape, log_factors, last, last + 1)
    middle = scaled(shape, np.sqrt(lower[0] * upper[0]))
    starts = [lower[1], middle] + ([least] if least is not scanned[first] else [])
    return starts, least


def _window_edge(shape: TimingPoint, log_factors: np.ndarray, inside: int,
                 outside: int) -> tuple[float, TimingPoint]:
    """(factor, point) at the window's edge between a feasible scanned factor and its
    infeasible neighbour, bisected in log factor; the scanned one at the scan's end."""
    if not 0 <= outside < len(log_factors):
        factor = float(np.exp(log_factors[inside]))
        return factor, scaled(shape, factor)
    good, bad = log_factors[inside], log_factors[outside]
    point = scaled(shape, np.exp(good))
    for _ in range(12):
        trial = scaled(shape, np.exp(0.5 * (good + bad)))
        if trial.max_ratio <= 1:
            good, point = 0.5 * (good + bad), trial
        else:
            bad = 0.5 * (good + bad)
    return float(np.exp(good)), point


def infeasible_message(point: TimingPoint, context: str) -> str:
    order, _, joint = np.unravel_index(np.argmax(point.ratios), point.ratios.shape)
    name = QUANTITIES[order]
    limit = point.problem.limits[order, joint]
    reached = point.ratios[order, :, joint].max() * limit
    given = "" if point.problem.at_rest else " with this start and end state"
    return (f"{context}: no timing{given} keeps joint {joint}'s {name} within its limit "
            f"{limit:g} (the closest timing found reaches {reached:g})")


def optimize_timing(problem: TimingProblem, context: str = "limits"
                    ) -> tuple[TimingPoint, int, bool]:
    """The best feasible point over all starts: (point, SLSQP iterations, converged)."""
    # a free cycle state starts at rest
    state = np.zeros_like(problem.limits) if problem.free_cycle_state else None
    shape = TimingPoint(problem, chord_timing(problem.points, problem.limits), state)
    starts, least = _starts(problem, shape)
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
                  cost: str = "time", **cost_options) -> Plan:
    """The timing of ``method`` through ``positions`` that minimizes ``cost`` within ``limits``.

    positions: (N, J) or (N,) via points. ``cost``: "time" (Σh), "time_jerk"
    (time_weight·Σh + jerk_weight·∫‖jerk‖² dt) or "time_energy" (acceleration instead of
    jerk, weight ``energy_weight``); weights default to 1. The returned trajectory's exact
    peaks are within the limits. Raises PlanningError for bad input and InfeasibleError,
    naming the joint and the quantity, when no timing satisfies the limits.
    """
    clock = time.perf_counter()
    spec = get_method(method)
    points = check_points(positions)
    if not isinstance(limits, Limits):
        raise PlanningError(f"limits: must be a Limits, got {type(limits).__name__}")
    table = limits.per_joint(points.shape[1])
    start_state, end_state = boundary_derivatives(spec, points.shape[1], start, end)
    objective = make_cost(cost, cost_options)
    check_boundary_feasible(start_state, end_state, table)
    problem = TimingProblem(spec, points, table, start_state, end_state, objective)
    with single_blas_thread():
        if problem.at_rest and not np.ptp(points, axis=0).any():
            point = TimingPoint(problem, np.full(problem.num_segments, TRIVIAL_SEGMENT_DURATION))
            iterations, status = 0, "trivial"
        else:
            point, iterations, converged = optimize_timing(problem)
            status = "optimal" if converged else "not_converged"
    trajectory = point.trajectory()
    return Plan(trajectory=trajectory, durations=trajectory.durations,
                total_time=trajectory.duration, iterations=iterations,
                compute_seconds=time.perf_counter() - clock, status=status,
                method=spec.name, cost=objective.name, objective=point.objective)
