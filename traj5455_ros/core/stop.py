"""A smooth stop from a moving state: jerk-continuous, within the limits, ending at rest.

The stop is a two-point 5455 trajectory (two quintics joined C3, see
``methods._split_layout``) from the current position, velocity, acceleration and jerk
to a rest point ahead, reached with zero velocity, acceleration and jerk. For a duration
T the trajectory is affine in the rest point, joint by joint, and the rest point that
minimizes ∫ jerk² dt is closed form (a ratio of two jerk inner products). The stop's
duration is the shortest T, on a geometric scan refined by bisection, whose exact peaks
are within the limits; when no scanned T is, the feasible durations may form a window
narrower than a scan step, searched around the least-violating one.

Not every state admits such a stop at every instant (a state on a limit with the next
derivative pushing outwards can only be left by the plan it belongs to); ``first_stop``
then tries later instants along the running motion, which itself stays within the limits
and ends at rest — so a stop within the limits always exists.
"""

from __future__ import annotations

from typing import Callable, Iterable

import numpy as np

from .boundary import BoundaryState
from .costs import make_cost
from .errors import InfeasibleError
from .interpolation import interpolate
from .timing import FEASIBILITY_TOLERANCE
from .trajectory import Trajectory

STOP_METHOD = "5455"    # with two via points: imposes v, a, j at both ends
# |derivative| / limit below this counts as rest: such a state needs no stop.
_REST = 1e-9
# Durations scanned, as factors of a rough stopping time (see _time_scale): wide
# enough for states near a limit, fine enough that bisection starts close.
_SCAN = 1.25 ** np.arange(-8, 25)
_BISECTIONS = 12
_GOLDEN_STEPS = 24

_JERK = make_cost("time_jerk", {})    # only its exact ∫ jerk² per piece and joint is used


def at_rest(state: np.ndarray, limits: np.ndarray) -> bool:
    """True when velocity, acceleration and jerk (rows 1-3 of (4, J)) are all ~0."""
    return bool(np.all(np.abs(state[1:]) <= _REST * limits))


def smoothest_stop(state: np.ndarray, duration: float) -> Trajectory:
    """The stop of this duration from ``state`` (4, J) with the least ∫ jerk² dt."""
    position = state[0]
    start = BoundaryState(*state[1:])
    in_place = interpolate(np.stack([position, position]), [duration], STOP_METHOD,
                           start=start)
    unit = interpolate(np.stack([np.zeros_like(position), np.ones_like(position)]),
                       [duration], STOP_METHOD)
    # jerk(d) = jerk_in_place + d · jerk_unit per joint; ∫ jerk² is least at
    # d = -<j_in_place, j_unit> / <j_unit, j_unit> (inner products by polarization)
    pieces = in_place.piece_durations
    cross = (_JERK.integral(in_place.normalized + unit.normalized, pieces)
             - _JERK.integral(in_place.normalized - unit.normalized, pieces)).sum(axis=0) / 4
    own = _JERK.integral(unit.normalized, pieces).sum(axis=0)
    return interpolate(np.stack([position, position - cross / own]), [duration],
                       STOP_METHOD, start=start)


def hold(position: np.ndarray, duration: float) -> Trajectory:
    """Rest at ``position`` (J,) for ``duration`` s: the stop of a robot already at rest."""
    return interpolate(np.stack([position, position]), [duration], STOP_METHOD)


def _time_scale(state: np.ndarray, limits: np.ndarray) -> float:
    """A rough time to bring the state to rest: speed off at the acceleration and jerk
    limits, plus removing the acceleration at the jerk limit (slowest joint)."""
    speed = np.abs(state[1])
    _, acceleration_limit, jerk_limit = limits
    brake = np.where(speed > acceleration_limit ** 2 / jerk_limit,
                     speed / acceleration_limit + acceleration_limit / jerk_limit,
                     2 * np.sqrt(speed / jerk_limit))
    return float(np.max(brake + np.abs(state[2]) / jerk_limit))


def _ratio(trajectory: Trajectory, limits: np.ndarray) -> float:
    """The largest exact peak / limit of the trajectory."""
    return float((trajectory.peaks().as_array() / limits).max())


def plan_stop(state: np.ndarray, limits: np.ndarray) -> Trajectory | None:
    """The shortest smoothest stop from ``state`` (4, J) within ``limits`` (3, J).

    None when the state is already at rest; InfeasibleError when no scanned duration
    keeps the stop within the limits (see ``first_stop``).
    """
    if at_rest(state, limits):
        return None
    durations = max(_time_scale(state, limits), 1e-3) * _SCAN
    ratios = []
    for index, duration in enumerate(durations):
        stop = smoothest_stop(state, duration)
        ratios.append(_ratio(stop, limits))
        if ratios[-1] <= 1 + FEASIBILITY_TOLERANCE:
            break
    else:
        # the feasible durations can form a window narrower than a scan step: look
        # between the neighbours of the least-violating scanned duration
        index = int(np.argmin(ratios))
        stop = _least_violating(state, limits, durations[max(index - 1, 0)],
                                durations[min(index + 1, len(durations) - 1)])
        if _ratio(stop, limits) > 1 + FEASIBILITY_TOLERANCE:
            raise InfeasibleError(
                "stop: no stop within the limits from this state "
                f"(velocity {state[1].tolist()}, acceleration {state[2].tolist()}, "
                f"jerk {state[3].tolist()})")
    if index == 0:
        return stop
    # bisect in log duration between the shorter infeasible scan and the feasible stop
    low, high = np.log(durations[index - 1]), np.log(stop.duration)
    for _ in range(_BISECTIONS):
        middle = smoothest_stop(state, float(np.exp(0.5 * (low + high))))
        if _ratio(middle, limits) <= 1 + FEASIBILITY_TOLERANCE:
            stop, high = middle, 0.5 * (low + high)
        else:
            low = 0.5 * (low + high)
    return stop


def _least_violating(state: np.ndarray, limits: np.ndarray, shortest: float,
                     longest: float) -> Trajectory:
    """Golden-section search of log duration for the least peak/limit ratio; returns
    early once a stop within the limits turns up."""
    golden = (np.sqrt(5) - 1) / 2

    def candidate(log_duration):
        stop = smoothest_stop(state, float(np.exp(log_duration)))
        return log_duration, stop, _ratio(stop, limits)

    low, high = np.log(shortest), np.log(longest)
    left, right = candidate(high - golden * (high - low)), candidate(low + golden * (high - low))
    for _ in range(_GOLDEN_STEPS):
        best = min(left, right, key=lambda c: c[2])
        if best[2] <= 1 + FEASIBILITY_TOLERANCE:
            break
        if left[2] < right[2]:
            high, right = right[0], left
            left = candidate(high - golden * (high - low))
        else:
            low, left = left[0], right
            right = candidate(low + golden * (high - low))
    return min(left, right, key=lambda c: c[2])[1]


def first_stop(state_at: Callable[[float], np.ndarray], times: Iterable[float],
               limits: np.ndarray) -> tuple[float, Trajectory | None]:
    """The first of the clock ``times`` from which a stop within the limits exists.

    ``state_at(t)`` is the running motion's (4, J) state. The last time should be where
    the running motion ends (at rest), which always works: the result is then
    (that time, None).
    """
    last = None
    for t in times:
        last = t
        try:
            return t, plan_stop(state_at(t), limits)
        except InfeasibleError:
            continue
    if last is None:
        raise ValueError("times: need at least one time")
    raise InfeasibleError("stop: no stop within the limits up to the end of the motion")
