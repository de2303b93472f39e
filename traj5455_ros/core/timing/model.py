"""The iterate model of the timing optimizer: one timing's trajectory, exact peak ratios,
and their analytic derivatives by the durations.

The variables are ``z = log h`` (positivity for free), with one constraint per
(derivative order, piece, joint): ``peak / limit ≤ 1``, where the peak is the exact one
of ``piece_peaks``. In normalized time the peak sits at a fixed candidate ``s*`` (an end
or a root of the next derivative), so by the envelope theorem

    d peak / d h = sign(f(s*)) · (∂f/∂ĉ · dĉ/dh)(s*) / h_p^m − m · peak / h_p · dh_p/dh

where ``∂f/∂ĉ · dĉ/dh`` comes from one adjoint solve per constraint with the same banded
factorization (``System.duration_gradients``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..assembly import COEFFICIENTS_PER_PIECE, FALLING, System
from ..costs import Cost
from ..errors import PlanningError
from ..methods import Method
from ..peaks import candidate_extremes, peak_values, piece_peaks, runner_up_peaks
from ..trajectory import Trajectory
from .progress import Watch

# Accepted excess of an exact peak over its limit, relative: far below any physical
# meaning, far above the rounding of the peaks themselves.
FEASIBILITY_TOLERANCE = 1e-12
# A timing the caller gives (``initial_durations``, a user's timing) counts as within the
# limits up to this relative excess: what re-interpolating a running plan from its state
# at a splice time adds by round-off (seen: 8e-12 … 7e-11).
GIVEN_TIMING_TOLERANCE = 1e-9
# The peak ratio of a timing too extreme to solve: far outside the limits, still finite.
_UNSOLVED_RATIO = 1e6
# Derivative orders of the limits: velocity, acceleration, jerk.
ORDERS = np.arange(1, 4)
# How far (as a factor) SLSQP may move a duration from its start when the ends move.
_LOG_BOUND = np.log(1e3)
# Log durations of a trial are clipped to ±this: 4e-44 to 3e43 s, where no timing is
# usable and h^5 (the jerk cost's) is still a finite, nonzero number.
_LOG_TRIAL_REACH = 100.0


def solve_timing(problem: "TimingProblem", durations: np.ndarray, start: np.ndarray,
                 end: np.ndarray) -> tuple[System, np.ndarray] | None:
    """The factored system and the coefficients (P, 6, J) of one timing, or None when it
    is too extreme to solve (a wild trial step may overflow), which counts as far outside
    the limits."""
    problem.watch.check()
    try:
        with np.errstate(all="ignore"):
            system = System(problem.layout, durations)
            coefficients = system.solve(problem.points, start, end)
    except PlanningError:
        return None
    return (system, coefficients) if np.all(np.isfinite(coefficients)) else None


def scan_ratios(problem: "TimingProblem", timings: np.ndarray) -> np.ndarray:
    """(K, 3, P, J) exact peak / limit ratios of K timings (K, S) with the problem's own
    boundary state, through one peak_values call (its per-call overhead, not the
    arithmetic, dominates at planner sizes: a scan costs ~5x less than point by point)."""
    layout = problem.layout
    pieces, joints = layout.num_pieces, problem.num_joints
    solved = [solve_timing(problem, durations, problem.start, problem.end)
              for durations in timings]
    ok = np.array([entry is not None for entry in solved])
    ratios = np.full((len(timings), 3, pieces, joints), _UNSOLVED_RATIO)
    if ok.any():
        # the systems' piece durations: those the coefficients were solved with (the
        # knot-time differences, see assembly.piece_knots)
        values = peak_values(np.concatenate([entry[1] for entry in solved if entry]),
                             np.concatenate([entry[0].piece_durations
                                             for entry in solved if entry]))
        ratios[ok] = np.moveaxis(values.reshape(3, -1, pieces, joints), 1, 0) \
            / problem.limits[:, None, :]
    return ratios


class TimingPoint:
    """The trajectory of one timing and what the optimizer needs of it, computed once.

    ``ratios`` (3, P, J): exact peak / limit of velocity, acceleration, jerk per piece and
    joint; constraint ids index ``ratios.ravel()``. ``cycle_state`` is the cycle state (3, J)
    when the problem optimizes it, else None.
    """

    def __init__(self, problem: "TimingProblem", durations: np.ndarray,
                 cycle_state: np.ndarray | None = None):
        self.problem = problem
        self.durations = durations
        self.cycle_state = cycle_state
        self.start, self.end = ((problem.start, problem.end) if cycle_state is None
                                else (cycle_state, cycle_state))
        layout = problem.layout
        self.piece_durations = durations[layout.segment] * layout.fraction
        shape = (3, layout.num_pieces, problem.num_joints)
        solved = solve_timing(problem, durations, self.start, self.end)
        if solved is not None:
            self.system, self.coefficients = solved
            # the durations the coefficients were solved with (assembly.piece_knots)
            self.piece_durations = self.system.piece_durations
            values, self.locations = piece_peaks(self.extremes, self.piece_durations)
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

    @cached_property
    def extremes(self) -> tuple[np.ndarray, np.ndarray]:
        """``peaks.candidate_extremes`` of the coefficients: kept for the runner-ups, which
        SLP asks for at every iterate."""
        return candidate_extremes(self.coefficients)

    @cached_property
    def runner_ups(self) -> tuple[np.ndarray, np.ndarray]:
        """Each constraint's largest other extreme (``peaks.runner_up_peaks``): its ratio
        and its normalized location, each (3, P, J)."""
        values, locations = runner_up_peaks(self.extremes, self.piece_durations)
        return values / self.problem.limits[:, None, :], locations

    def _peak_basis(self, ids: np.ndarray, locations: np.ndarray | None = None) -> np.ndarray:
        """(C, 6): d ratio / d ĉ of the peak's piece and joint, at the peak's fixed
        normalized location (envelope theorem), or at ``locations`` (C,)."""
        order, _, _ = np.unravel_index(ids, self.ratios.shape)
        piece, joint = self.piece_joint(ids)
        location = self.locations.ravel()[ids] if locations is None else locations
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
        if self.system is None:
            # an unusable trial (solve_timing): its constant ratios point nowhere; their
            # formula would divide zero peaks by durations that underflowed to zero
            self._jacobians = (ids.copy(), np.zeros((len(ids), problem.num_segments)),
                               np.zeros(problem.num_segments))
            return self._jacobians[1:]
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
                 free_cycle_state: bool = False, state_bound: float = 1.0,
                 watch: Watch | None = None):
        self.method = method
        self.watch = watch or Watch()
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
            z = np.concatenate([z, (point.cycle_state / self.limits).ravel()])
        return z

    def point(self, z: np.ndarray) -> TimingPoint:
        state = (z[self.num_segments:].reshape(3, -1) * self.limits
                 if self.free_cycle_state else None)
        # SLSQP's line search may try a step of thousands in log durations (a 200-point
        # straight line from rest did): such a trial is unusable whatever its exact value,
        # and kept finite its cost stays finite, so the line search backs off from it (an
        # infinite cost was accepted as an iterate, after which every step was a NaN)
        durations = np.exp(np.clip(z[:self.num_segments], -_LOG_TRIAL_REACH, _LOG_TRIAL_REACH))
        return TimingPoint(self, durations, state)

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



@dataclass
class Run:
    """One solver run from one start."""

    point: TimingPoint                  # where the solver stopped, maybe a hair outside the limits
    best_feasible: TimingPoint | None   # the lowest-cost evaluated point within them
    iterations: int
    converged: bool
