"""The ROS-free planner runtime the planner node delegates to.

Requests in (``submit``, ``plan_via_points``, ``cancel``, ``feedback``), setpoints out
(``tick``), what happened to each request as plain events (``take_events``), each plan
sampled for publication (``take_plans``). Times are clock seconds from any epoch; the
caller passes ``now`` to every call, so simulated time drives it exactly like a clock.

Data flows one way: request → validation (request.py) → start state and job
(splice.py) → planning off the caller's thread (worker.py, job.py) → timeline → stream.
Every method of ``core.methods.METHODS`` plans from rest; a request arriving during a
motion needs a method that imposes the start jerk (``parameters.SPLICE_METHODS``) and is
rejected otherwise, with a reason naming ``method``.

Nothing under the lock takes time proportional to a request or a plan: requests are
checked against the bounds (``bounds.py``) before anything is built, plans are computed
and sampled in the worker, and a running plan is stopped (a process worker is killed and
replaced by a warm spare) on a cancel, a newer request or ``max_compute_time``. So
requests are rejected or queued at once and ``tick`` keeps its rate whatever is planned.
All public methods take one lock: node callbacks may run on several executor threads.
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict
from dataclasses import dataclass
from functools import partial

import numpy as np

from ..common.parameter_schema import ParameterError
from ..core.errors import InfeasibleError, InputError, PlanningError
from ..core.limits import QUANTITIES
from ..core.stop import first_stop, hold, plan_stop
from .bounds import PlanBounds
from .cycle import CycleRequest, CycleRun, cycle_job, parameter_cycle
from .job import VIA_STOP, motion_segments
from .outcome import Level, Outcome, OutcomeEvent, OutcomeLog
from .parameters import SPLICE_METHODS, PlannerParameters
from .request import Request, RequestData, validate_request, via_point_request
from .splice import (LAST_COMMAND, MAX_ATTEMPTS, REQUEST, RUNNING_PLAN, SpliceLead,
                     planning_job, start_state)
from .stream import Setpoints, StreamSchedule, grid_time_at_or_after, plan_message
from .supervision import Supervisor, measurement_time
from .timeline import STOP, Segment, Timeline
from .worker import Finished, PlanningWorker, make_executor

# Planning ends are kept this long (in requests) for ``wait_for_planning``.
_REMEMBERED = 64


@dataclass(frozen=True)
class Status:
    """The node's state for /diagnostics: ``message`` is idle, planning, moving or stopping."""

    level: Level
    message: str
    values: dict[str, str]


def _numbers(values) -> str:
    return ", ".join(f"{v:.6g}" for v in np.ravel(values))


def _check_splice_method(method: str) -> None:
    """PlanningError unless ``method`` can start from a running plan's state.

    A spliced start imposes the running plan's jerk. The core refuses a nonzero one for
    a method without a start jerk condition, naming ``start.jerk`` — a field the request
    never set — so the reason here names the parameter to change instead, whatever the
    jerk at the splice happens to be.
    """
    if method not in SPLICE_METHODS:
        raise PlanningError(
            f"method: {method} cannot start from a running motion (it does not impose the "
            f"start jerk; {', '.join(SPLICE_METHODS)} do): send the request once the robot "
            f"is at rest, or set method to one of those")


class Planner:
    def __init__(self, parameters: PlannerParameters, worker: PlanningWorker | None = None,
                 clock_offset: float = 0.0):
        """``clock_offset`` is added to the clock times events report (start_time,
        at_rest_time), e.g. the epoch of a caller counting seconds from its start."""
        self._parameters = parameters
        self._clock_offset = clock_offset
        self._worker = worker or PlanningWorker(partial(make_executor, parameters.worker))
        self._worker.max_compute_time = parameters.max_compute_time
        self._lock = threading.RLock()
        self._planning_ended = threading.Condition(self._lock)
        self._timeline = Timeline(parameters.num_joints)
        self._stream = StreamSchedule(parameters.joint_names, parameters.period,
                                      parameters.window_size)
        self._supervisor = Supervisor(parameters.joint_names, parameters.feedback_timeout,
                                      parameters.max_tracking_error)
        self._lead = SpliceLead(parameters.period, parameters.window_size)
        # a cancel's stop waits only for its own search (tens of ms), never for a planning
        # lead (seconds after a long plan): measured apart
        self._stop_lead = SpliceLead(parameters.period, parameters.window_size)
        self._measured_velocity: np.ndarray | None = None   # (J,) from the last two
        self._log = OutcomeLog()
        self._requests: dict[int, Request] = {}     # being planned (kept for a replan)
        self._taken_over: dict[int, int] = {}       # request cut by a splice -> its successor
        self._events: list[OutcomeEvent] = []
        self._plans: list[Setpoints] = []
        self._ended: OrderedDict[int, OutcomeEvent] = OrderedDict()
        self._next_id = 1
        self._newest_checked = 0     # newest request that passed its checks
        self._last_compute: float | None = None
        self._cycle: CycleRun | None = None         # the repetitive task last started

    @property
    def parameters(self) -> PlannerParameters:
        return self._parameters

    # ---- inputs ---------------------------------------------------------------------

    def submit(self, data: RequestData, now: float) -> int:
        """Accept a request; returns its id. Bad requests are rejected at once (an event),
        leaving the current motion and any request being planned untouched."""
        with self._lock:
            request_id = self._receive()
            parameters = self._parameters
        # checked outside the lock: thousands of points take tens of milliseconds, which
        # neither the stream nor other requests wait for
        try:
            request, error = self._validate(data, parameters), None
        except InputError as rejection:
            request, error = None, str(rejection)
        with self._lock:
            if not self._log.is_open(request_id):
                pass                    # a cancel or an abort ended it meanwhile
            elif error is not None:
                self._record(request_id, Outcome.REJECTED, error, now)
            elif request_id < self._newest_checked:
                self._record(request_id, Outcome.SUPERSEDED,
                             f"request {self._newest_checked} arrived while it was checked",
                             now)
            else:
                self._newest_checked = request_id
                self._plan(request_id, request, now, attempt=0)
        return request_id

    def plan_via_points(self, now: float) -> int:
        """Accept the request of the via_points parameter (the ~/plan service)."""
        with self._lock:
            rows = self._parameters.via_point_rows
            if not len(rows):
                request_id = self._receive()
                self._record(request_id, Outcome.REJECTED,
                             "via_points: empty; set the parameter to N x J values "
                             "(row-major, joint_names order)", now)
                return request_id
            data = via_point_request(rows, self._parameters.joint_names)
        return self.submit(data, now)

    def run_cycle(self, now: float) -> int:
        """Accept the repetitive task of the cycle_* parameters (the ~/run_cycle service)."""
        with self._lock:
            try:
                request = parameter_cycle(self._parameters)
                bounds = PlanBounds.of(self._parameters)
                for phase in (request.speed_up, request.cycle, request.slow_down):
                    bounds.check_point_count(len(phase))
            except InputError as error:
                return self.reject(str(error), now)
            return self.submit_cycle(request, now)

    def submit_cycle(self, request: CycleRequest, now: float) -> int:
        """Accept a repetitive task (see cycle.py); it starts from rest."""
        with self._lock:
            request_id = self._receive()
            if self._timeline.is_moving(now) or self._worker.busy:
                self._record(request_id, Outcome.REJECTED,
                             "run_cycle: a repetitive task starts from rest; cancel the "
                             "running motion first", now)
                return request_id
            self._requests[request_id] = request

            def build(start_now: float):
                measured = self._supervisor.measured(start_now)
                commanded = self._timeline.state(start_now)
                if measured is not None:
                    start, source = measured, "measured"
                elif commanded is not None:
                    start, source = commanded[0], "last command"
                else:
                    start, source = request.speed_up[0], "request"
                return cycle_job(request_id, request, start, start_now, self._parameters,
                                 source)

            self._worker.submit(request_id, build, now)
            return request_id

    def cancel(self, now: float) -> str:
        """Stop smoothly (jerk-continuous, within the limits); returns what happens."""
        with self._lock:
            discarded = self._discard_planning(now)
            if not self._timeline.is_moving(now):
                if not discarded:
                    return "nothing was moving"
                ids = ", ".join(map(str, discarded))
                stopped = ("its planning stopped" if self._worker.stops_running_jobs
                           else "its planning finishes unused")
                return f"cancelled request {ids} before it was planned ({stopped}); " \
                       f"nothing was moving"
            # a repetitive task's slow-down from its next junction is a splice, no search
            slow_down = self._cycle_slow_down(now)
            if slow_down is not None:
                at_rest, cycles = slow_down
                return self._record_cancel("slowing down from the next junction", at_rest,
                                           now, {"cycles": str(cycles)})
            earliest = max(now + self._stop_lead.lead(), self._stream.committed_time)
            version, timeline = self._timeline.version, self._timeline.snapshot()
        # the stop is searched outside the lock (a scan of durations: tens of ms on a busy
        # machine, which the stream must not wait for), from a time far enough ahead that
        # the stream has not sent it by then
        searching = time.perf_counter()
        found = self._first_stop(timeline, earliest)
        self._stop_lead.record(time.perf_counter() - searching)
        with self._lock:
            if self._timeline.version != version or found[0] < self._stream.committed_time:
                # the motion changed meanwhile, or the search outlasted its lead
                found = self._first_stop(self._timeline,
                                         max(now, self._stream.committed_time))
            self._discard_planning(now)        # what arrived meanwhile
            return self._record_cancel("stopping", self._splice_stop(*found), now, {})

    def _record_cancel(self, how: str, at_rest: float, now: float,
                       values: dict[str, str]) -> str:
        cancelled = self._log.open_ids()
        for request_id in cancelled:
            self._record(request_id, Outcome.CANCELLED,
                         f"cancelled: {how}, at rest in {at_rest - now:.3g} s", now,
                         {"at_rest_time": self._label(at_rest), **values})
        if not cancelled:       # the motion completed while its stop was searched
            return "nothing was moving: the motion ended before the stop"
        return f"{how}: at rest in {at_rest - now:.3g} s"

    def reject(self, reason: str, now: float) -> int:
        """A request refused before it reached validation (e.g. an action goal's
        tolerances): it gets an id and its rejected outcome on the same stream."""
        with self._lock:
            request_id = self._receive()
            self._record(request_id, Outcome.REJECTED, reason, now)
            return request_id

    def abort(self, reason: str, now: float) -> None:
        """Stop smoothly and abort the executing request with ``reason`` (an action's
        path tolerance), as the planner's own supervision does."""
        with self._lock:
            if self._timeline.is_moving(now):
                self._abort(reason, now)

    def commanded(self, now: float) -> tuple[int | None, np.ndarray | None]:
        """The request executing at ``now`` (None: none, or a stop) and the commanded
        (4, J) state then (None before anything was commanded)."""
        with self._lock:
            segment = self._timeline.segment_at(now)
            return (None if segment is None else segment.request_id,
                    self._timeline.state(now))

    def feedback(self, names, positions, now: float, stamp: float | None = None) -> None:
        """A measured joint state (names, positions) for clock time ``stamp`` (None:
        unstamped), arriving ``now``; FeedbackError if unusable."""
        with self._lock:
            measured = measurement_time(stamp, now)
            segment = self._timeline.segment_at(measured)
            tracked = segment is not None and segment.request_id is not None \
                and self._log.is_open(segment.request_id)
            commanded = segment.state(measured, count=1)[0] if tracked else None
            before, interval = self._supervisor.measured(now), self._supervisor.age(measured)
            self._supervisor.record(names, positions, measured, commanded)
            # the measured velocity, for a stop that starts where the robot is
            self._measured_velocity = None if before is None or not interval or interval < 0 \
                else (self._supervisor.measured(now) - before) / interval

    def update_parameters(self, parameters: PlannerParameters) -> None:
        """New values for later requests (joint_names and publish_rate are fixed)."""
        with self._lock:
            if (parameters.joint_names != self._parameters.joint_names
                    or parameters.publish_rate != self._parameters.publish_rate):
                raise ParameterError("joint_names, publish_rate: fixed after start-up")
            self._parameters = parameters
            self._stream.window_size = parameters.window_size
            self._lead.window_size = self._stop_lead.window_size = parameters.window_size
            self._worker.max_compute_time = parameters.max_compute_time
            self._supervisor.feedback_timeout = parameters.feedback_timeout
            self._supervisor.max_tracking_error = parameters.max_tracking_error

    # ---- the clock --------------------------------------------------------------------

    def tick(self, now: float) -> list[Setpoints]:
        """Advance to ``now``: collect plans, finish segments, supervise, and return the
        stream message due now (a list of 0 or 1)."""
        with self._lock:
            for finished in self._worker.poll(now):
                self._finish_planning(finished, now)
            self._count_cycles(self._timeline.advance(now), now)
            self._settle(now)
            excess = self._supervisor.excess(now)
            if excess is not None:
                self._abort(excess, now)
            message = self._stream.setpoints(self._timeline, now)
            return [] if message is None else [message]

    # ---- outputs ------------------------------------------------------------------------

    def needs_ticks(self, now: float) -> bool:
        """False while ``tick`` has nothing to do until the next input: no request open,
        nothing planning, moving or left to stream."""
        with self._lock:
            return bool(self._log.open_ids()) or self._worker.busy \
                or self._timeline.is_moving(now) or self._stream.pending(self._timeline)

    def has_news(self) -> bool:
        """True when events or plans wait to be taken."""
        with self._lock:
            return bool(self._events or self._plans)

    def take_events(self) -> list[OutcomeEvent]:
        with self._lock:
            events, self._events = self._events, []
            return events

    def take_plans(self) -> list[Setpoints]:
        """Each accepted plan, sampled at publish_rate, stamped with its start time."""
        with self._lock:
            plans, self._plans = self._plans, []
            return plans

    def wait_for_planning(self, request_id: int, timeout: float) -> OutcomeEvent | None:
        """The event that ended the request's planning (planned, rejected, or superseded or
        cancelled before), waiting up to ``timeout`` s of wall time; None if still running.
        Someone else must keep calling ``tick`` meanwhile."""
        with self._planning_ended:
            self._planning_ended.wait_for(lambda: request_id in self._ended, timeout)
            return self._ended.get(request_id)

    def status(self, now: float) -> Status:
        with self._lock:
            segment = self._timeline.segment_at(now)
            if segment is not None:
                state = "stopping" if segment.kind == STOP else "moving"
            else:
                state = "planning" if self._worker.busy else "idle"
            age = self._supervisor.age(now)
            error = self._supervisor.tracking_error(now)
            values = {
                "executing_request": "" if segment is None or segment.request_id is None
                else str(segment.request_id),
                "open_requests": " ".join(map(str, self._log.open_ids())),
                "feedback_age": "never" if age is None else f"{age:.3g}",
                "tracking_error": "" if error is None else f"{error:.6g}",
                "last_compute_time": "" if self._last_compute is None
                else f"{self._last_compute:.4g}",
                "splice_lead": f"{self._lead.lead():.4g}",
                "worker": self._parameters.worker,
            }
            fresh = self._supervisor.fresh(now)
            return Status(Level.OK if fresh else Level.WARN, state, values)

    def close(self) -> None:
        """Stop the worker at once: a running plan is killed (process worker) or left to
        its daemon thread; waiting ones are dropped. Returns within about a second."""
        with self._lock:
            self._worker.close()

    # ---- internals --------------------------------------------------------------------

    def _label(self, t: float) -> str:
        return f"{self._clock_offset + t:.9f}"

    def _receive(self) -> int:
        request_id, self._next_id = self._next_id, self._next_id + 1
        self._log.receive(request_id)
        return request_id

    def _record(self, request_id: int, outcome: Outcome, reason: str, now: float,
                values: dict[str, str] | None = None, level: Level | None = None) -> None:
        before = self._log.state(request_id)
        event = self._log.record(request_id, outcome, reason, now, values, level)
        self._events.append(event)
        if before is None:      # the request's planning ended: planned, rejected, or never
            self._ended[request_id] = event
            while len(self._ended) > _REMEMBERED:
                self._ended.popitem(last=False)
            self._planning_ended.notify_all()

    @staticmethod
    def _validate(data: RequestData, parameters: PlannerParameters) -> Request:
        """The request checked field by field and against the bounds, or PlanningError."""
        bounds = PlanBounds.of(parameters)
        if not isinstance(data, RequestData):
            raise PlanningError(f"request: must be a RequestData, got {type(data).__name__}")
        bounds.check_point_count(len(data.points))
        request = validate_request(data, parameters.joint_names, parameters.limit_table)
        if request.times is not None:
            bounds.check_duration(float(request.times[-1]),
                                  f"points[{request.num_points - 1}].time_from_start",
                                  "the given timing takes")
        else:
            bounds.check_positions(request.positions, parameters.limit_table[0], "points")
        return request

    def _plan(self, request_id: int, request: Request, now: float, attempt: int,
              late_lead: float | None = None) -> None:
        self._requests[request_id] = request

        def build(start_now: float):
            period = self._parameters.period
            lead = grid_time_at_or_after(start_now + self._lead.lead(late_lead), period) \
                - start_now
            start = start_state(self._timeline, self._supervisor.measured(start_now), request,
                                start_now, lead)
            if start.source == RUNNING_PLAN:
                _check_splice_method(self._parameters.method)
            return planning_job(request_id, request, start, self._parameters, attempt, lead)

        for superseded in self._worker.submit(request_id, build, now):
            self._requests.pop(superseded, None)
            self._record(superseded, Outcome.SUPERSEDED,
                         f"request {request_id} arrived before it was planned", now)

    def _finish_planning(self, finished: Finished, now: float) -> None:
        request_id, result = finished.request_id, finished.result
        request = self._requests.pop(request_id)
        if result is None and finished.error is None:       # stopped for a newer one
            self._record(request_id, Outcome.SUPERSEDED,
                         "a newer request arrived while it was planned", now)
            return
        if result is not None:
            self._lead.record(result.compute_seconds)
            self._last_compute = result.compute_seconds
        error = finished.error or result.error
        if error is not None:
            values = {} if result is None else {"compute_time": f"{result.compute_seconds:.4g}"}
            self._record(request_id, Outcome.REJECTED, error, now, values)
            return
        job, motion = result.job, result.motion
        values = {
            "method": job.method, "cost": job.cost, "total_time": f"{motion.duration:.6g}",
            "compute_time": f"{result.compute_seconds:.4g}", "iterations": str(motion.iterations),
            "status": motion.status.value, "start": job.start_source, "splice": motion.splice,
            **{f"peak_{name}": _numbers(peak) for name, peak in
               zip(QUANTITIES, motion.peaks())},
        }
        reason, level = self._planned_reason(job.start_source, motion.splice)
        if finished.superseded:
            self._record(request_id, Outcome.PLANNED, reason, now, values, level)
            self._record(request_id, Outcome.SUPERSEDED,
                         "a newer request arrived while it was planned", now)
            return
        end = self._timeline.end_time
        from_rest = job.start_source != RUNNING_PLAN or end is None or end <= job.start_time
        if from_rest:
            # nothing moves before it: start now rather than at the time planning began
            start_time = grid_time_at_or_after(
                max(job.start_time, now, end if end is not None else now),
                self._parameters.period)
        elif job.start_time < self._stream.committed_time:
            self._replan_late(request_id, request, result.compute_seconds, job, now)
            return
        else:
            start_time = job.start_time
        segments = motion_segments(motion, start_time, request_id)
        if job.cycle is not None:
            self._cycle = CycleRun(request_id, request.repetitions, segments)
            values.update(cycle_time=f"{self._cycle.cycle.duration:.6g}",
                          repetitions=str(request.repetitions))
        for cut in self._timeline.splice(start_time, segments):
            self._taken_over[cut] = request_id
        values["start_time"] = self._label(start_time)
        self._record(request_id, Outcome.PLANNED, reason, now, values, level)
        self._plans.append(plan_message(self._timeline, result.samples, start_time, now,
                                        self._parameters.period))
        self._settle(now)

    def _planned_reason(self, source: str, splice: str) -> tuple[str, Level]:
        timeout = self._parameters.feedback_timeout
        if source == LAST_COMMAND:
            return (f"no feedback within feedback_timeout ({timeout:g} s): started from the "
                    f"last commanded position", Level.WARN)
        if source == REQUEST:
            return (f"no feedback within feedback_timeout ({timeout:g} s): started from the "
                    f"request's first point", Level.WARN)
        if splice == VIA_STOP:
            return ("no timing reaches the via points directly from the running motion's "
                    "state: stops first, then moves from rest", Level.OK)
        return "", Level.OK

    def _replan_late(self, request_id: int, request: Request, compute: float, job,
                     now: float) -> None:
        if job.attempt + 1 >= MAX_ATTEMPTS:
            self._record(request_id, Outcome.REJECTED,
                         f"planning ({compute:.3g} s) outlasted the splice lead "
                         f"{MAX_ATTEMPTS} times: the running motion moved on", now,
                         {"compute_time": f"{compute:.4g}"})
            return
        self._plan(request_id, request, now, job.attempt + 1, late_lead=job.lead)

    def _settle(self, now: float) -> None:
        """Final outcomes of planned requests whose segments are all gone."""
        live = self._timeline.request_ids()
        for request_id in self._log.open_ids():
            if self._log.state(request_id) not in (Outcome.PLANNED, Outcome.CYCLE) \
                    or request_id in live:
                continue
            successor = self._taken_over.pop(request_id, None)
            if successor is None:
                self._record(request_id, Outcome.COMPLETED, "", now)
            else:
                self._record(request_id, Outcome.SUPERSEDED,
                             f"request {successor} took over", now)
        for request_id in list(self._taken_over):
            if not self._log.is_open(request_id):
                del self._taken_over[request_id]

    def _count_cycles(self, ended: list[Segment], now: float) -> None:
        """A ``cycle`` outcome per cycle of the running task that ended by ``now``."""
        run = self._cycle
        if run is None or not self._log.is_open(run.request_id):
            return
        cycle_times, added = run.completed_cycles(ended, self._timeline)
        for count, cycle_time in enumerate(cycle_times, run.completed - len(cycle_times) + 1):
            self._record(run.request_id, Outcome.CYCLE, "", now,
                         {"cycle": str(count), "cycle_time": f"{cycle_time:.6g}"})
        if added:       # the plan from the splice on, as a request's plan is published
            self._plans.append(self._timeline_plan(added[0].start_time, now))

    def _timeline_plan(self, start: float, now: float) -> Setpoints:
        """The timeline from clock time ``start`` to its end as a ~/planned_trajectory
        message on the stream's grid (a cycle's junction is off the grid)."""
        period = self._parameters.period
        grid_start = grid_time_at_or_after(start, period)
        duration = max(self._timeline.end_time - grid_start, 0.0)
        offsets = np.append(np.arange(0.0, duration - 1e-3 * period, period), duration)
        samples = Setpoints(0.0, self._parameters.joint_names, offsets,
                            *self._timeline.states(grid_start + offsets))
        return plan_message(self._timeline, samples, grid_start, now, period)

    def _cycle_slow_down(self, now: float) -> tuple[float, int] | None:
        """On a cancel during a repetitive task: its slow-down from the next junction the
        stream has not committed; returns when at rest and the cycles completed by then,
        None if that does not apply."""
        run = self._cycle
        segment = self._timeline.segment_at(now)
        if run is None or segment is None or segment.request_id != run.request_id \
                or not self._log.is_open(run.request_id):
            return None
        return run.slow_down_from_next_junction(
            self._timeline, max(now, self._stream.committed_time))

    def _discard_planning(self, now: float) -> list[int]:
        """Cancel the requests being planned or waiting; returns their ids."""
        discarded = self._worker.discard()
        for request_id in discarded:
            self._requests.pop(request_id, None)
            self._record(request_id, Outcome.CANCELLED, "cancelled before it was planned", now)
        return discarded

    def _first_stop(self, timeline: Timeline, earliest: float):
        """(start, stop or None) of the first stop within the limits from ``earliest`` on
        the grid along ``timeline``'s motion (its end, at rest, always works)."""
        period = self._parameters.period
        end = timeline.end_time
        start = grid_time_at_or_after(earliest, period)
        times = list(np.arange(start, end, period)) + [end]
        return first_stop(timeline.state, times, self._parameters.limit_table)

    def _splice_stop(self, stop_time: float, stop) -> float:
        """Run ``stop`` (None: the motion is at rest there) from ``stop_time``; returns
        when at rest."""
        segments = [] if stop is None else [Segment(stop, stop_time, None, STOP)]
        self._timeline.splice(stop_time, segments)
        self._supervisor.clear_tracking()
        return self._timeline.end_time

    def _stop_where_measured(self, now: float) -> float:
        """Splice, at ``now``, a stop from the measured state (the robot does not follow
        the plan, so a stop from the plan's state would command a jump); returns when at
        rest. The velocity is the last two measurements' difference, within the limits;
        none known: hold the measured position."""
        limits = self._parameters.limit_table
        position = self._supervisor.measured(now)
        if position is None:
            # an abort on older feedback than the planner's (an action's path tolerance,
            # checked off the stream thread) once that went stale: nothing measured to
            # stop from, so the plan's own earliest stop (searched here: a rare case)
            return self._splice_stop(*self._first_stop(
                self._timeline, max(now, self._stream.committed_time)))
        velocity = np.zeros_like(position) if self._measured_velocity is None else \
            np.clip(self._measured_velocity, -limits[0], limits[0])
        position = position + velocity * self._supervisor.age(now)
        state = np.vstack([position, velocity, np.zeros((2, len(position)))])
        try:
            stop = plan_stop(state, limits) or hold(position, self._parameters.period)
        except InfeasibleError:     # not expected from a state with zero acceleration
            stop = hold(position, self._parameters.period)
        self._timeline.splice(now, [Segment(stop, now, None, STOP)])
        self._supervisor.clear_tracking()
        return self._timeline.end_time

    def _abort(self, reason: str, now: float) -> None:
        segment = self._timeline.segment_at(now)
        executing = None if segment is None else segment.request_id
        for request_id in self._worker.discard():
            self._requests.pop(request_id, None)
            self._record(request_id, Outcome.CANCELLED, f"motion aborted: {reason}", now)
        at_rest = self._stop_where_measured(now)
        for request_id in self._log.open_ids():
            outcome = Outcome.ABORTED if request_id == executing else Outcome.CANCELLED
            self._record(request_id, outcome,
                         reason if outcome is Outcome.ABORTED else f"motion aborted: {reason}",
                         now, {"at_rest_time": self._label(at_rest)})
