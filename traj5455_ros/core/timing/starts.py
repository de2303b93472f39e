"""Starting timings: the chord timing scaled onto the limits, and, from a moving boundary
state, scans that find the narrow set of feasible timings.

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

import numpy as np

from .feasibility import rest_scale, scale_timing
from .model import FEASIBILITY_TOLERANCE, ORDERS, TimingPoint, TimingProblem, scan_ratios

# Segments without displacement still need time (to turn around); their share of the
# chord-length start, relative to the median segment.
_IDLE_SEGMENT_SHARE = 0.25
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
# A displacement a joint covers at its limits within this time counts as no motion
# (see motion_tolerance).
NEGLIGIBLE_MOTION_TIME = 1e-9   # s


def motion_tolerance(limits: np.ndarray) -> np.ndarray:
    """(J,) the largest displacement of a joint that counts as no motion: what the joint
    covers at its limits within NEGLIGIBLE_MOTION_TIME, min(V·τ, A·τ², J·τ³).

    Why a tolerance: planned as motion, a displacement d takes about (d/J)^(1/3), e.g.
    1e-104 s for d = 2.2e-313, and its peaks come from subnormal numbers that have lost
    their precision (such a request once came back as a 4.4e60 s "optimal" plan). Below
    the tolerance a joint could not move measurably in any controller period; the
    trajectory still passes through the given points exactly (nothing is clamped).
    """
    return np.min(limits * NEGLIGIBLE_MOTION_TIME ** ORDERS[:, None], axis=0)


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


def boundary_time_scale(start: np.ndarray, end: np.ndarray, limits: np.ndarray) -> float:
    """A time over which the imposed boundary derivatives alone could be brought to rest."""
    states = np.abs(np.concatenate([start, end], axis=1))
    twice = np.concatenate([limits, limits], axis=1)
    return float(np.max([states[0] / twice[1], np.sqrt(states[0] / twice[2]),
                         states[1] / twice[2]]))


def starting_points(problem: TimingProblem, shape: TimingPoint, initial: TimingPoint | None = None
            ) -> tuple[list[TimingPoint], TimingPoint]:
    """Starting points, and the least-violating point seen (for error messages).

    From rest (and for a free cycle state, which starts at rest): the chord timing scaled
    onto the limits (feasible, one limit binding). With an imposed moving state the
    feasible timings form a narrow, oddly shaped set, possibly with several local minima;
    two kinds of start look for it (``_window_starts``, ``_boundary_starts``).
    ``initial`` (the caller's timing, within the limits but for round-off) is one more.
    """
    at_rest = np.zeros_like(problem.limits)     # the closed form's reference
    reference = rest_scale(TimingPoint(problem, shape.durations, at_rest).ratios)
    if problem.at_rest or problem.free_cycle_state:
        starts = [scale_timing(shape, reference)]
        least = starts[0]
    else:
        if not displacements(problem.points, problem.limits).any():
            # no motion: only the boundary state sets the time scale
            reference = boundary_time_scale(problem.start, problem.end, problem.limits) \
                / shape.durations.mean()
        starts, least = _window_starts(shape, reference)
        boundary = _boundary_starts(scale_timing(shape, reference))
        starts += boundary
        least = min([least, *boundary], key=lambda p: p.max_ratio)
    if initial is not None:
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


