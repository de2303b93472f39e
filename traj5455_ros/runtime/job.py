"""One planning job: everything a request needs planned, as picklable plain data.

``run_job`` is a pure function of the job, so the worker can run it in a thread or in a
separate process. It returns the motion as trajectories to run one after another:

* the plan itself — minimum time (``plan_min_time``) or the user's timing
  (``interpolate``, rejected if it breaks a limit);
* before it, when a spliced start state admits no direct plan: a stop, then the plan
  from rest at the stop point ("via stop"). A moving start with via points close ahead
  often has no feasible timing at all (a random search over timings finds none either),
  while a stop and a rest-to-rest plan always exist;
* after it, when the request ends moving (an end state): a stop, so the stream always
  ends at rest even if no further request arrives.

The worker also samples the motion for ~/planned_trajectory (``JobResult.samples``), so
that the node's threads never spend time proportional to a plan's length; the plan's
duration is checked against the bounds (``bounds.py``) first, so the samples fit.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..core.boundary import BoundaryState
from ..core.errors import InfeasibleError, PlanningError
from ..core.interpolation import interpolate
from ..core.limits import QUANTITIES, Limits
from ..core.timing import (GIVEN_TIMING_TOLERANCE, PlanStatus, plan_min_time,
                           single_blas_thread)
from ..core.stop import plan_stop
from ..core.trajectory import Trajectory
from .bounds import PlanBounds
from .stream import Setpoints, sample_segments
from .timeline import MOTION, STOP, Segment

DIRECT = "direct"
VIA_STOP = "via stop"


@dataclass(frozen=True)
class PlanningJob:
    """A request made concrete: via points from the start state, timing, limits, method.

    ``positions`` (N, J) with the start position first; ``durations`` (N-1,) the user's
    timing or None for minimum time; ``limits`` (3, J); ``start_time`` the clock time the
    motion begins; ``lead``: how far ahead of planning that was, for a splice;
    ``may_stop_first``: a spliced minimum-time request may go via a stop;
    ``initial_durations`` (N-1,): a timing for minimum-time planning to start from as
    well (the running plan's remaining one), or None. ``bounds``: what the plan may cost,
    and the sampling period of ``JobResult.samples``.
    """

    request_id: int
    joint_names: tuple[str, ...]
    positions: np.ndarray
    durations: np.ndarray | None
    start: BoundaryState
    end: BoundaryState
    start_time: float
    start_source: str
    limits: np.ndarray
    method: str
    cost: str
    bounds: PlanBounds
    cost_options: dict = field(default_factory=dict)
    may_stop_first: bool = False
    attempt: int = 0
    lead: float = 0.0
    initial_durations: np.ndarray | None = None
    cycle: object | None = None     # a repetitive task (cycle.CyclePhases): plans itself


@dataclass(frozen=True)
class PlannedMotion:
    """Trajectories to run back to back: ``pieces`` of (kind, trajectory)."""

    pieces: tuple[tuple[str, Trajectory], ...]
    splice: str                 # DIRECT or VIA_STOP
    iterations: int
    status: PlanStatus

    @property
    def duration(self) -> float:
        return float(sum(trajectory.duration for _, trajectory in self.pieces))

    def peaks(self) -> np.ndarray:
        """(3, J) peak |velocity|, |acceleration|, |jerk| over all pieces."""
        return np.max([trajectory.peaks().as_array() for _, trajectory in self.pieces], axis=0)


@dataclass(frozen=True)
class JobResult:
    """``samples``: the motion every ``bounds.sample_period`` from its start (stamp 0) and
    its exact end, as ``stream.sample_segments`` makes them."""

    job: PlanningJob
    motion: PlannedMotion | None
    error: str | None
    compute_seconds: float
    samples: Setpoints | None = None


def run_job(job: PlanningJob) -> JobResult:
    """Plan ``job``; planning errors become ``JobResult.error`` (a reason naming the field)."""
    clock = time.perf_counter()
    try:
        with single_blas_thread():
            motion = _plan_motion(job)
        job.bounds.check_duration(motion.duration, "points", "the plan takes")
        samples = sample_motion(motion, job.joint_names, job.bounds.sample_period)
    except PlanningError as error:
        return JobResult(job, None, str(error), time.perf_counter() - clock)
    except MemoryError:
        return JobResult(job, None, f"points: planning {len(job.positions)} via points ran "
                         f"out of memory; send fewer (max_via_points "
                         f"{job.bounds.max_via_points})", time.perf_counter() - clock)
    return JobResult(job, motion, None, time.perf_counter() - clock, samples)


def motion_segments(motion: PlannedMotion, start_time: float,
                    request_id: int | None) -> list[Segment]:
    """The motion's pieces placed one after another from clock ``start_time``."""
    segments, t = [], start_time
    for kind, trajectory in motion.pieces:
        segments.append(Segment(trajectory, t, request_id, kind))
        t += trajectory.duration
    return segments


def sample_motion(motion: PlannedMotion, joint_names, period: float) -> Setpoints:
    """The motion sampled every ``period`` from its start (stamp 0), its end included."""
    return sample_segments(motion_segments(motion, 0.0, None), joint_names, period)


def _segment_words(trajectory: Trajectory, order: int, joint: int) -> str:
    """Where the worst peak of ``order`` for ``joint`` lies, as the segment between the
    motion's via points and the time_from_start it ends at."""
    piece = int(np.argmax(trajectory.piece_peaks[order, :, joint]))
    breakpoints = trajectory.breakpoints
    middle = (trajectory.knots[piece] + trajectory.knots[piece + 1]) / 2
    segment = int(np.searchsorted(breakpoints, middle)) - 1
    return (f"in segment {segment} (from time_from_start {breakpoints[segment]:g} s to "
            f"{breakpoints[segment + 1]:g} s)")


def _user_timing(job: PlanningJob) -> Trajectory:
    trajectory = interpolate(job.positions, job.durations, job.method, job.start, job.end)
    ratios = trajectory.peaks().as_array() / job.limits
    if ratios.max() > 1 + GIVEN_TIMING_TOLERANCE:
        order, joint = np.unravel_index(np.argmax(ratios), ratios.shape)
        name = QUANTITIES[order]
        raise InfeasibleError(
            f"time_from_start: the given timing takes joint {job.joint_names[joint]!r} to "
            f"{name} {ratios[order, joint] * job.limits[order, joint]:g}, beyond "
            f"max_{name} {job.limits[order, joint]:g}, "
            f"{_segment_words(trajectory, order, joint)}")
    return trajectory


def _minimum_time(job: PlanningJob, positions: np.ndarray, start: BoundaryState,
                  initial_durations: np.ndarray | None = None):
    return plan_min_time(positions, Limits(*job.limits), job.method, start, job.end,
                         job.cost, initial_durations=initial_durations,
                         max_compute_time=job.bounds.max_compute_time, **job.cost_options)


def _plan_motion(job: PlanningJob) -> PlannedMotion:
    if job.cycle is not None:
        return job.cycle.plan(job)
    pieces: list[tuple[str, Trajectory]] = []
    if job.durations is not None:
        trajectory, splice, iterations = _user_timing(job), DIRECT, 0
        status = PlanStatus.USER_TIMING
    else:
        try:
            plan = _minimum_time(job, job.positions, job.start, job.initial_durations)
            splice = DIRECT
        except InfeasibleError:
            if not job.may_stop_first:
                raise
            stop = plan_stop(np.vstack([job.positions[0], job.start.derivatives(
                len(job.joint_names), "start")]), job.limits)
            rest = stop.kinematics(stop.duration)[0]
            pieces.append((STOP, stop))
            plan = _minimum_time(job, np.vstack([rest, job.positions[1:]]), BoundaryState())
            splice = VIA_STOP
        trajectory, iterations, status = plan.trajectory, plan.iterations, plan.status
    pieces.append((MOTION, trajectory))
    final = trajectory.kinematics(trajectory.duration)
    if np.any(final[1:]):
        try:
            end_stop = plan_stop(final, job.limits)
        except InfeasibleError:
            raise InfeasibleError(
                f"points[-1]: no stop within the limits from this end state "
                f"(velocity {final[1].tolist()}, acceleration {final[2].tolist()})") from None
        if end_stop is not None:
            pieces.append((STOP, end_stop))
    return PlannedMotion(tuple(pieces), splice, iterations, status)
