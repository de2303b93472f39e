"""The paper's repetitive task through the planner runtime: speed-up via points from rest,
a cycle repeated ``repetitions`` times (0: until cancelled), slow-down via points to rest.

Planning is ``core.repetitive.plan_repetitive`` (the cycle once, with the same velocity,
acceleration and jerk at both ends; speed-up into and slow-down out of that state), run
in the worker like any plan. Its time does not depend on the repetitions, and neither
does the timeline: the worker lays out (and samples, for ~/planned_trajectory) the
speed-up, at most ``CYCLES_AHEAD`` cycles and the slow-down, and ``CycleRun`` splices one more cycle in front of the slow-down each time a
cycle completes, while cycles remain. The slow-down is therefore always scheduled: the
stream ends at rest even if nothing else happens. Every junction joins equal states, so
the stream is jerk-continuous throughout.

A cancel during the task runs the slow-down from the next junction the stream has not
yet committed (the end of the speed-up or of a cycle): it starts in the very state the
cycle ends in, so it is always within the limits. Only when no junction is ahead (in the
slow-down itself) is the cancel the smooth stop of any motion. Each completed cycle is an
outcome (``cycle``, with its count and cycle time), then one final outcome.

A task starts from rest at its speed-up's first point: one farther than start_tolerance
from the start position gets the start position prepended, as a request's first via
point does; a task requested during a motion is rejected (cancel first).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..core.boundary import BoundaryState
from ..common.parameter_schema import ParameterError
from ..core.limits import Limits
from ..core.repetitive import plan_repetitive
from .bounds import PlanBounds
from .job import DIRECT, PlannedMotion, PlanningJob
from .parameters import PlannerParameters
from .timeline import MOTION, Segment, Timeline

CYCLE = "cycle"             # the timeline kind of a cycle's segment
CYCLES_AHEAD = 2            # cycles scheduled beyond the running one, at most
PHASES = ("speed_up", "cycle", "slow_down")


@dataclass(frozen=True)
class CycleRequest:
    """The three phases (N_i, J) in the configured joint order, and the repetitions."""

    speed_up: np.ndarray
    cycle: np.ndarray
    slow_down: np.ndarray
    repetitions: int

    @property
    def endless(self) -> bool:
        return self.repetitions == 0


@dataclass(frozen=True)
class CyclePhases:
    """What a planning job carries for a repetitive task (picklable); ``plan`` is what
    the worker runs for it."""

    speed_up: np.ndarray
    cycle: np.ndarray
    slow_down: np.ndarray
    cycles: int                 # scheduled from the start (``first_cycles``)

    def plan(self, job: PlanningJob) -> PlannedMotion:
        """Speed-up, ``cycles`` cycles, slow-down as pieces (kinds MOTION, CYCLE…,
        MOTION): the task's start on the timeline."""
        plan = plan_repetitive(self.speed_up, self.cycle, self.slow_down, 1,
                               Limits(*job.limits), job.method)
        phases = (plan.speed_up, plan.cycle, plan.slow_down)
        statuses = {phase.status for phase in phases}
        return PlannedMotion(
            ((MOTION, plan.speed_up.trajectory),
             *((CYCLE, plan.cycle.trajectory),) * self.cycles,
             (MOTION, plan.slow_down.trajectory)), DIRECT,
            sum(phase.iterations for phase in phases),
            "optimal" if statuses <= {"optimal", "trivial"} else "not_converged")


def parameter_cycle(parameters: PlannerParameters) -> CycleRequest:
    """The task of the cycle_* parameters; ParameterError naming the parameter."""
    joints = parameters.num_joints
    phases = {}
    for phase, name in zip(PHASES, ("cycle_speed_up", "cycle_points", "cycle_slow_down")):
        values = np.array(getattr(parameters, name), dtype=float)
        if len(values) < 2 * joints:
            raise ParameterError(f"{name}: needs at least 2 via points (row-major N x "
                                f"{joints}, joint_names order), got {len(values)} values")
        phases[phase] = values.reshape(-1, joints)
    return CycleRequest(repetitions=parameters.cycle_repetitions, **phases)


def first_cycles(repetitions: int) -> int:
    """Cycles on the timeline when a task of ``repetitions`` (0: endless) starts."""
    return CYCLES_AHEAD if repetitions == 0 else min(repetitions, CYCLES_AHEAD)


def cycle_job(request_id: int, request: CycleRequest, start: np.ndarray, now: float,
              parameters: PlannerParameters, source: str) -> PlanningJob:
    """The planning job of a task starting at rest at ``start`` (J,) now."""
    speed_up = request.speed_up
    if np.max(np.abs(speed_up[0] - start)) > parameters.start_tolerance:
        speed_up = np.vstack([start, speed_up])
    else:
        speed_up = np.vstack([start, speed_up[1:]])
    return PlanningJob(
        request_id=request_id, joint_names=parameters.joint_names,
        positions=speed_up, durations=None, start=BoundaryState(), end=BoundaryState(),
        start_time=now, start_source=source,
        limits=parameters.limit_table, method=parameters.method, cost="time",
        bounds=PlanBounds.of(parameters),
        cycle=CyclePhases(speed_up, request.cycle, request.slow_down,
                          first_cycles(request.repetitions)))


class CycleRun:
    """A running task on the timeline: keeps cycles scheduled, counts them, and turns a
    cancel into the slow-down from the next junction."""

    def __init__(self, request_id: int, repetitions: int, segments: list[Segment]):
        """``segments``: the task as it starts (speed-up, its first cycles, slow-down)."""
        self.request_id = request_id
        self.repetitions = repetitions              # 0: until cancelled
        self.speed_up, self.slow_down = segments[0], segments[-1]
        self.cycle = segments[1].trajectory
        self.completed = 0
        self.scheduled = len(segments) - 2
        self.cancelled = False

    def _more(self, scheduled: int) -> bool:
        return not self.cancelled and (self.repetitions == 0 or scheduled < self.repetitions)

    def completed_cycles(self, ended: Sequence[Segment],
                         timeline: Timeline) -> tuple[list[float], list[Segment]]:
        """Cycle times of the cycles among ``ended`` (segments the timeline dropped), and
        the segments spliced in: one more cycle before the slow-down for each, while
        cycles remain."""
        times, added = [], []
        for segment in ended:
            cut_short = segment.end_time < segment.start_time + segment.trajectory.duration
            if segment.request_id != self.request_id or segment.kind != CYCLE or cut_short:
                continue
            self.completed += 1
            times.append(segment.end_time - segment.start_time)
            start = self._slow_down_start(timeline)
            if self._more(self.scheduled) and start is not None:
                more = [Segment(self.cycle, start, self.request_id, CYCLE),
                        Segment(self.slow_down.trajectory, start + self.cycle.duration,
                                self.request_id, MOTION)]
                timeline.splice(start, more)
                added += more
                self.scheduled += 1
        return times, added

    def slow_down_from_next_junction(self, timeline: Timeline,
                                     earliest: float) -> tuple[float, int] | None:
        """On a cancel: the slow-down from the first junction at or after ``earliest``;
        returns when the task is at rest then and how many cycles it will have completed,
        or None if no junction is ahead (the caller stops smoothly instead)."""
        self.cancelled = True
        own = [s for s in timeline.segments if s.request_id == self.request_id]
        # every segment but the last (the slow-down) ends at a junction
        junctions = [s.end_time for s in own[:-1] if s.end_time >= earliest]
        if not junctions:
            return None
        junction = min(junctions)
        cycles = self.completed + sum(s.kind == CYCLE and s.end_time <= junction for s in own)
        timeline.splice(junction, [Segment(self.slow_down.trajectory, junction,
                                           self.request_id, MOTION)])
        return timeline.end_time, cycles

    def _slow_down_start(self, timeline: Timeline) -> float | None:
        last = [s for s in timeline.segments if s.request_id == self.request_id]
        return last[-1].start_time if last and last[-1].kind == MOTION else None
