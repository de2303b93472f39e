"""Feasibility: boundary states no timing can meet, closed-form scaling onto the limits,
and the small step that puts a point a hair outside the limits back inside."""

from __future__ import annotations

import numpy as np

from ..errors import InfeasibleError
from ..limits import QUANTITIES
from .model import FEASIBILITY_TOLERANCE, ORDERS, Run, TimingPoint

# Restoring a point the solver left a hair (at most _PROJECTION_REACH, relative) outside the
# limits: ratios above 1 - _NEAR_ACTIVE take part and end at 1 - _PROJECTION_MARGIN (the
# linearization error of such a step is far below the margin).
_NEAR_ACTIVE = 1e-6
_PROJECTION_MARGIN = 1e-10
_PROJECTION_STEPS = 3
_PROJECTION_REACH = 1e-3
# The way back toward a feasible timing: halved until the cost its bracket can still give
# up is below this, relative, in at most _SECTION_STEPS evaluations (2^-40 of the way).
# SLSQP itself stops at 1e-7 to 1e-8 (slsqp._FTOL); 1e-12 took 12 evaluations of a
# 36-evaluation plan (pick & place) to win back 1e-12 of its time.
_SECTION_RESOLUTION = 1e-9
_SECTION_STEPS = 40
_PROJECTION_MAX_STEP = 0.1      # in log duration: beyond it the step is no longer a hair


def rest_scale(ratios: np.ndarray) -> float:
    """The uniform duration factor that puts a rest-to-rest trajectory exactly on its
    tightest limit: velocity scales as 1/s, acceleration 1/s², jerk 1/s³.
    ``ratios`` (3, ...) peak/limit per order."""
    tightest = ratios.reshape(3, -1).max(axis=1)
    return float(max(tightest[0], np.sqrt(tightest[1]), np.cbrt(tightest[2])))


def segment_time_factors(point: TimingPoint) -> np.ndarray:
    """(S,) each segment's ``rest_scale`` of its own pieces' peaks: the factor that would
    put that segment alone on its tightest limit if its peaks scaled only with its own
    duration."""
    factors = (point.ratios ** (1.0 / ORDERS)[:, None, None]).max(axis=(0, 2))
    per_segment = np.zeros(point.problem.num_segments)
    np.maximum.at(per_segment, point.problem.layout.segment, factors)
    return per_segment


def scale_timing(point: TimingPoint, factor: float) -> TimingPoint:
    """The point with every duration times ``factor``; a free cycle state is scaled along
    (velocity / s, acceleration / s², jerk / s³), which leaves the normalized
    coefficients unchanged, as rest does."""
    state = (None if point.cycle_state is None
             else point.cycle_state / factor ** ORDERS[:, None])
    return TimingPoint(point.problem, point.durations * factor, state)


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


def feasible_step(point: TimingPoint) -> TimingPoint | None:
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
    return scaled_onto_limits(point)


def feasible_results(run: Run) -> list[TimingPoint]:
    """The feasible points a solver run reached: where it stopped, stepped inside if it
    stopped a hair outside (SLSQP may), and the best feasible point it evaluated."""
    return [point for point in (feasible_step(run.point), run.best_feasible) if point]


def toward_feasible(near: TimingPoint, feasible: TimingPoint) -> TimingPoint | None:
    """A feasible point where the line in log-durations from ``near`` (a hair outside the
    limits) to ``feasible`` enters the limits, by bisection until the cost the bracket can
    still give up is below _SECTION_RESOLUTION; None if none was found short of
    ``feasible`` itself. The peaks are continuous along that line, so a point inside
    exists arbitrarily close to where it leaves the limits, whatever the local Jacobian
    says (next to a millisecond segment a linear step can miss the narrow window).

    Not regula falsi: ``feasible`` usually sits on the limits, so the secant lands next to
    it, and the line may leave and re-enter the limits (seen on random stretches), where
    the secant converges on the crossing farthest from ``near``.
    """
    if near.problem.free_cycle_state:
        return None
    start, end = np.log(near.durations), np.log(feasible.durations)
    # the cost is linear along the line to first order: what a bracket can give up
    cost_per_width = abs(feasible.objective - near.objective)
    outside, inside, best = 0.0, 1.0, None
    for _ in range(_SECTION_STEPS):
        if (inside - outside) * cost_per_width <= _SECTION_RESOLUTION * abs(near.objective):
            break
        middle = 0.5 * (inside + outside)
        point = TimingPoint(near.problem, np.exp(start + middle * (end - start)))
        if point.feasible:
            inside, best = middle, point
        else:
            outside = middle
    return best


def scaled_onto_limits(point: TimingPoint) -> TimingPoint | None:
    """``point`` scaled uniformly onto its tightest limit (closed form when every peak
    scales with the timing: from rest, or with a free cycle state); None if rounding
    still leaves a peak above after a few ulps more."""
    factor = rest_scale(point.ratios)
    for _ in range(4):      # a few ulps more if rounding left the peak a hair above
        candidate = scale_timing(point, factor)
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


def infeasible_message(point: TimingPoint, context: str) -> str:
    order, _, joint = np.unravel_index(np.argmax(point.ratios), point.ratios.shape)
    name = QUANTITIES[order]
    limit = point.problem.limits[order, joint]
    reached = point.ratios[order, :, joint].max() * limit
    given = "" if point.problem.at_rest else " with this start and end state"
    return (f"{context}: no timing{given} keeps joint {joint}'s {name} within its limit "
            f"{limit:g} (the closest timing found reaches {reached:g})")


