"""Where and in what state a new motion starts, and the planning job that follows from it.

During a motion, a request is planned from the running plan's state at the splice time
— position, velocity, acceleration and jerk, all imposed (5455, 545, 5555 and bspl5j
impose all three derivatives at the start) — so the commanded setpoints stay C3 across
the switch. The splice time is the first time of the stream's grid (``stream.py``) a
lead ahead of now that covers the planning latency and the stream window already sent:

    lead = max(2 periods, 2 × the longest of the last 8 compute times + 1 period)
           + (window_size - 1) periods

(50 ms assumed before the first plan); a retry's lead is at least twice the late one. A
plan that arrives after its splice time — the stream already committed setpoints past
it — is planned again from a later splice time, up to ``MAX_ATTEMPTS`` times, then
rejected.

When idle, a motion starts from the measured position (fresh feedback); without
feedback, from the last commanded position, or, before anything was commanded, from
the request's first point. The request's own start state (first point's velocities and
accelerations) applies only then.

The start position and the request's via points are joined by one rule: a first point
within ``start_tolerance`` of the start position is replaced by it (no tiny first
segment); a farther one gets the start position prepended as the first via point. With
the user's timing, a positive first time_from_start is the time to get from the start
to the first point; a zero one requires the first point within the tolerance.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from ..core.boundary import BoundaryState
from ..core.errors import PlanningError
from .bounds import PlanBounds
from .job import PlanningJob
from .parameters import PlannerParameters
from .request import Request
from .timeline import Timeline

RUNNING_PLAN = "running plan"
MEASURED = "measured"
LAST_COMMAND = "last command"
REQUEST = "request"

MAX_ATTEMPTS = 4
_LEAD_PERIODS = 2
_LEAD_SAFETY = 2.0
_ASSUMED_COMPUTE = 0.05     # s, before any plan was measured
_RECENT = 8


@dataclass(frozen=True)
class StartState:
    """A motion's start: clock ``time``, ``kinematics`` (4, J) pos/vel/acc/jerk, its ``source``;
    ``remaining_durations`` (R,) the running plan's timing from ``time`` on (see
    ``remaining_durations``), None when the start is not on a running plan."""

    time: float
    kinematics: np.ndarray
    source: str
    remaining_durations: np.ndarray | None = None

    @property
    def position(self) -> np.ndarray:
        return self.kinematics[0]


class SpliceLead:
    """How far ahead of now to splice, from the compute times measured so far."""

    def __init__(self, period: float, window_size: int = 1):
        self.period = period
        self.window_size = window_size
        self.recent: deque[float] = deque(maxlen=_RECENT)

    def record(self, compute_seconds: float) -> None:
        self.recent.append(compute_seconds)

    def lead(self, late: float | None = None) -> float:
        """Twice the slowest recent plan plus a period (at least two periods), plus the
        window the stream has sent ahead. A retry after a plan that came later than its
        splice (``late``: the lead that plan had) gets at least twice that lead, so retries
        converge; not twice the lead on top of the late plan's own compute time, which
        ``record`` has taken in: a plan that turns back (0.9 s, after 0.04 s from rest)
        would otherwise be put off past the end of a 6 s motion."""
        compute = max(self.recent) if self.recent else _ASSUMED_COMPUTE
        base = max(_LEAD_PERIODS * self.period, _LEAD_SAFETY * compute + self.period)
        lead = base + (self.window_size - 1) * self.period
        return lead if late is None else max(lead, 2 * late)


def start_state(timeline: Timeline, measured: np.ndarray | None, request: Request,
                now: float, lead: float) -> StartState:
    """Where a motion planned now begins (see the module docstring for the sources)."""
    if timeline.is_moving(now):
        splice_time = now + lead
        return StartState(splice_time, timeline.state(splice_time), RUNNING_PLAN,
                          remaining_durations(timeline, splice_time))
    start = request.start or BoundaryState()
    derivatives = start.derivatives(request.positions.shape[1], "start")
    if measured is not None:
        position, source = measured, MEASURED
    else:
        commanded = timeline.state(now)
        if commanded is not None:
            position, source = commanded[0], LAST_COMMAND
        else:
            position, source = request.positions[0], REQUEST
    return StartState(now, np.vstack([position, derivatives]), source)


def remaining_durations(timeline: Timeline, t: float) -> np.ndarray | None:
    """(R,) the trajectory running at clock time t, timed from t: the time to its next via
    point, then its later segment durations; None when nothing runs at t."""
    segment = timeline.segment_at(t)
    if segment is None:
        return None
    local = t - segment.start_time
    breakpoints = segment.trajectory.breakpoints
    return np.diff(np.append(local, breakpoints[breakpoints > local]))


def join(request: Request, start: StartState,
         start_tolerance: float) -> tuple[np.ndarray, np.ndarray | None]:
    """(N', J) via points beginning at the start position, and (N'-1,) durations or None."""
    points = request.positions
    distance = float(np.max(np.abs(points[0] - start.position)))
    near = distance <= start_tolerance
    if request.times is None:
        if near and len(points) > 1:
            return np.vstack([start.position, points[1:]]), None
        if near and start.source != RUNNING_PLAN:
            raise PlanningError(
                f"points: the only via point is within start_tolerance "
                f"({start_tolerance:g}) of the start ({start.source}): nothing to move")
        return np.vstack([start.position, points]), None
    if request.times[0] > 0:
        return np.vstack([start.position, points]), np.diff(np.append(0.0, request.times))
    if not near:
        raise PlanningError(
            f"points[0].time_from_start: 0 s, but points[0] is {distance:g} from the start "
            f"({start.source}, start_tolerance {start_tolerance:g}); give it a positive "
            f"time_from_start to get there")
    return np.vstack([start.position, points[1:]]), np.diff(request.times)


def planning_job(request_id: int, request: Request, start: StartState,
                 parameters: PlannerParameters, attempt: int = 0,
                 lead: float = 0.0) -> PlanningJob:
    """The job that plans ``request`` from ``start`` with the current parameters.

    A minimum-time request with as many segments as the running plan has left gets that
    timing as a warm start: a request that resends the remaining via points then plans
    no worse, by its cost, than the motion it replaces whenever that timing fits the
    limits (the core ignores a timing that does not).
    """
    positions, durations = join(request, start, parameters.start_tolerance)
    bounds = PlanBounds.of(parameters)
    if durations is None:
        bounds.check_positions(positions, parameters.limit_table[0], "points")
    remaining = start.remaining_durations
    fits = durations is None and remaining is not None and len(remaining) == len(positions) - 1
    return PlanningJob(
        request_id=request_id, joint_names=parameters.joint_names, positions=positions,
        durations=durations, start=BoundaryState(*start.kinematics[1:]), end=request.end,
        start_time=start.time, start_source=start.source, limits=parameters.limit_table,
        method=parameters.method, cost=parameters.cost, bounds=bounds,
        cost_options=parameters.cost_options,
        may_stop_first=start.source == RUNNING_PLAN and durations is None, attempt=attempt,
        lead=lead,
        initial_durations=remaining if fits else None)
