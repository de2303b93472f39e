"""The planner runtime driving the simulated gantry, in simulated time, without ROS.

What the two nodes do over topics, done here by calls: the planner's stream
(``Planner.tick``, every 1/publish_rate) commands the gantry with each message's first
point ahead (``gantry_command``, as the gantry node does), and every gantry step
(1/state_rate) feeds the measured position back (``Planner.feedback``), as
``joint_states`` does.
Events are scheduled on integer-nanosecond grids so neither rate drifts against the
other; a tick and a step due at the same instant run tick first, so the gantry takes the
newest message at once (a topic would deliver it a little later).

Planning runs inline (``InlineExecutor``): it takes no simulated time, so a run is
deterministic and its motion starts at the tick that submitted it. Splicing and its
latency are the planner's own business and are not what this harness measures.
"""

from __future__ import annotations

from concurrent.futures import Executor, Future
from dataclasses import dataclass

import numpy as np

from ..common.joints import joint_indices
from ..runtime.cycle import CycleRequest, first_cycles
from ..core.errors import InputError
from ..runtime.outcome import FINAL, Outcome, OutcomeEvent
from ..runtime.parameters import PlannerParameters
from ..runtime.planner import Planner
from ..runtime.request import RequestData
from ..runtime.worker import PlanningWorker
from .gantry_command import gantry_command
from .gantry_model import GantryModel

__all__ = ["ClosedLoopError", "ClosedLoopRun", "InlineExecutor", "run_closed_loop"]

SETTLE_TIME = 0.5       # s simulated after the final outcome: the residual-vibration window
TIMEOUT = 600.0         # s simulated without a final outcome: the run gives up


class ClosedLoopError(InputError):
    """Planner and gantry set up so that they cannot run together; names the field."""


class InlineExecutor(Executor):
    """Runs each submitted call at once, in the caller's thread."""

    def submit(self, fn, /, *args, **kwargs) -> Future:
        future: Future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as error:  # noqa: BLE001 — the worker reports it as the job's failure
            future.set_exception(error)
        return future


@dataclass(frozen=True)
class ClosedLoopRun:
    """What happened in one run. S gantry samples, K plan samples, J joints.

    ``times`` (S,) sample instants [s] (the first is the initial state, t = 0);
    ``positions``, ``velocities``, ``end_effector_acceleration`` (S, J) the gantry's true
    (noise-free) state; ``commands`` (S, J) the command the gantry held after each sample;
    ``plan_times`` (K,), ``plan_positions``, ``plan_velocities``, ``plan_accelerations``
    (K, J) the accepted plans as the planner samples them for ``~/planned_trajectory``;
    ``start_time``/``end_time`` of the planned motion (None when nothing was planned).
    """

    joint_names: tuple[str, ...]
    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    end_effector_acceleration: np.ndarray
    commands: np.ndarray
    plan_times: np.ndarray
    plan_positions: np.ndarray
    plan_velocities: np.ndarray
    plan_accelerations: np.ndarray
    events: tuple[OutcomeEvent, ...]
    start_time: float | None
    end_time: float | None
    method: str
    gantry_step: float
    publish_period: float

    @property
    def outcome(self) -> Outcome | None:
        """The request's final outcome (None: the run timed out before one)."""
        finals = [event.outcome for event in self.events if event.outcome in FINAL]
        return finals[-1] if finals else None

    @property
    def reason(self) -> str:
        """Why the request ended as it did ('' for a completion)."""
        finals = [event for event in self.events if event.outcome in FINAL]
        return finals[-1].reason if finals else "no final outcome before the timeout"


def run_closed_loop(request: RequestData | CycleRequest,
                    planner_parameters: PlannerParameters,
                    gantry: GantryModel, gantry_joints: tuple[str, ...],
                    settle_time: float = SETTLE_TIME, timeout: float = TIMEOUT,
                    method: str | None = None) -> ClosedLoopRun:
    """Submit ``request`` (a repetitive task: ``CycleRequest``) at t = 0 and run until its
    final outcome plus ``settle_time``.

    ``gantry`` is a fresh model (its step is the gantry's state period) whose axes are
    ``gantry_joints``; the planner must plan exactly those joints. ``method`` overrides
    the planner's method for this run (validated as the parameter; ParameterError): any
    method of ``core.methods.METHODS``, the comparison methods included, since a run
    plans one request from rest.
    """
    if set(gantry_joints) != set(planner_parameters.joint_names):
        raise ClosedLoopError(
            f"joint_names: the planner plans {', '.join(planner_parameters.joint_names)} but "
            f"the gantry has {', '.join(gantry_joints)}")
    if gantry.num_axes != len(gantry_joints):
        raise ClosedLoopError(f"gantry_joints: {len(gantry_joints)} names for a gantry of "
                              f"{gantry.num_axes} axes")
    if method is not None:
        planner_parameters = planner_parameters.replace({"method": method})
    planner = Planner(planner_parameters, PlanningWorker(InlineExecutor))
    try:
        return _run(planner, request, gantry, tuple(gantry_joints), settle_time, timeout)
    finally:
        planner.close()


def _check_fits(planned: OutcomeEvent, timeout: float) -> None:
    """Refuse at once a plan that runs past ``timeout``: simulated to the end, it would
    compute for minutes (600 s simulated: ~100 s here) only to report no outcome."""
    values = planned.values
    end = float(values["start_time"]) + float(values["total_time"])
    field = "points"
    if "repetitions" in values:     # the plan holds the task's first cycles
        repetitions, field = int(values["repetitions"]), "repetitions"
        if repetitions == 0:
            raise ClosedLoopError(f"repetitions: 0 repeats until cancelled; a simulated run "
                                  f"lasts at most {timeout:g} s")
        end += (repetitions - first_cycles(repetitions)) * float(values["cycle_time"])
    if end > timeout:
        raise ClosedLoopError(f"{field}: the planned motion ends {end:.6g} s into the run, "
                              f"beyond the {timeout:g} s a simulated run may last")


def _run(planner: Planner, request: RequestData | CycleRequest, gantry: GantryModel,
         gantry_joints: tuple[str, ...], settle_time: float, timeout: float) -> ClosedLoopRun:
    parameters = planner.parameters
    step_ns = round(gantry.step_size * 1e9)
    period_ns = round(1e9 / parameters.publish_rate)
    settle_ns, timeout_ns = round(settle_time * 1e9), round(timeout * 1e9)

    state = gantry.true_state
    times, positions, velocities, accelerations, commands = [state.time], [state.position], \
        [state.velocity], [state.end_effector_acceleration], [state.position]
    held = state.position
    command = None
    events: list[OutcomeEvent] = []
    plans = []

    planner.feedback(gantry_joints, gantry.measured_state.position, 0.0)
    if isinstance(request, CycleRequest):
        planner.submit_cycle(request, 0.0)
    else:
        planner.submit(request, 0.0)
    next_tick, next_step, done_at = 0, step_ns, None
    while True:
        now_ns = min(next_tick, next_step)
        if done_at is not None and now_ns > done_at:
            break
        now = now_ns * 1e-9
        if now_ns == next_tick:
            for message in planner.tick(now):
                command = gantry_command(message.joint_names, message.positions,
                                         message.time_from_start, gantry_joints)
            taken = planner.take_events()
            for event in taken:
                if event.outcome is Outcome.PLANNED:
                    _check_fits(event, timeout)
            events.extend(taken)
            plans.extend(planner.take_plans())
            if done_at is None and (any(e.outcome in FINAL for e in events)
                                    or now_ns >= timeout_ns):
                done_at = now_ns + settle_ns
            next_tick += period_ns
        if now_ns == next_step:
            gantry.step(command)
            if command is not None:
                held, command = command, None   # the model holds it from now on
            planner.feedback(gantry_joints, gantry.measured_state.position, now)
            state = gantry.true_state
            times.append(now)
            positions.append(state.position)
            velocities.append(state.velocity)
            accelerations.append(state.end_effector_acceleration)
            commands.append(held)
            next_step += step_ns

    if plans:
        # the planner's joint order, put in the gantry's
        order = joint_indices(parameters.joint_names, gantry_joints, "joint_names")
        # a later plan replaces an earlier one from its stamp on (a splice)
        kept = [(p.stamp + p.time_from_start) < (later.stamp if later else np.inf)
                for p, later in zip(plans, plans[1:] + [None])]
        plan_times = np.concatenate([(p.stamp + p.time_from_start)[k]
                                     for p, k in zip(plans, kept)])
        plan_positions, plan_velocities, plan_accelerations = (
            np.concatenate([getattr(p, name)[k] for p, k in zip(plans, kept)])[:, order]
            for name in ("positions", "velocities", "accelerations"))
        start_time, end_time = float(plans[0].stamp), float(plan_times[-1])
    else:
        plan_times = np.zeros(0)
        plan_positions = plan_velocities = plan_accelerations = \
            np.zeros((0, len(gantry_joints)))
        start_time = end_time = None
    return ClosedLoopRun(
        joint_names=gantry_joints, times=np.array(times), positions=np.array(positions),
        velocities=np.array(velocities), end_effector_acceleration=np.array(accelerations),
        commands=np.array(commands), plan_times=plan_times, plan_positions=plan_positions,
        plan_velocities=plan_velocities, plan_accelerations=plan_accelerations,
        events=tuple(events), start_time=start_time, end_time=end_time,
        method=parameters.method, gantry_step=gantry.step_size,
        publish_period=period_ns / 1e9)
