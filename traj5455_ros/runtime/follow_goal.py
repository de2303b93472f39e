"""FollowJointTrajectory goals on the planner runtime, ROS-free; the action's node module
only converts messages.

A goal becomes one planner request, so action goals, topic requests and ~/plan share one
queue (a goal arriving during a motion is spliced jerk-continuously like any request)
and one outcome stream (~/outcome). Every accepted goal ends in exactly one result:

* its ``trajectory``: joint names in any order, all configured joints; a missing or an
  unknown joint is INVALID_JOINTS. ``goal_timing`` says what ``time_from_start`` means:
  ``retime`` — the positions are via points, planned for minimum time with the node's
  method and limits (velocities and accelerations of the points are ignored: they belong
  to the sender's timing); ``keep`` — the times are the durations, checked against the
  limits, and the first and last points' velocities/accelerations are the start and end
  states (interior ones are ignored: the method sets them). A timing that breaks a limit
  is INVALID_GOAL naming the joint, the segment and the quantity; so is any other
  rejected request, with the planner's reason.
* while it executes, ``path_tolerance`` is checked on every feedback message (desired
  from the plan at the feedback's arrival, actual from feedback): a violation stops the
  motion smoothly within the limits and ends the goal PATH_TOLERANCE_VIOLATED once at
  rest. The planner's own supervision (max_tracking_error, lost feedback) ends it the
  same way, with its reason.
* at the planned end, ``goal_tolerance`` must hold within ``goal_time_tolerance``
  (0: the node's ``goal_time_tolerance``): SUCCESSFUL as soon as a feedback message lies
  inside, GOAL_TOLERANCE_VIOLATED when the time runs out. With no goal tolerance checked
  the goal succeeds at the planned end.
* a cancel is the smooth stop of ~/cancel; the result (canceled) follows once at rest.
* a newer request (goal, topic or service) takes over: the goal is aborted with a reason
  saying it was superseded (INVALID_GOAL, the code joint_trajectory_controller reports
  for a preempted goal).

Times are the planner's clock seconds; ``clock_offset`` is the planner's, to read the
``at_rest_time`` its events carry.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from enum import Enum, IntEnum
from typing import Sequence

import numpy as np

from ..core.errors import InputError, JointNamesError
from .outcome import Outcome, OutcomeEvent
from .planner import Planner
from ..common.joints import joint_indices
from .request import PointData, RequestData
from .tolerances import (GoalError, JointToleranceData, Tolerances, default_tolerances,
                         first_violation, resolve_tolerances)

GOAL_TIMINGS = ("retime", "keep")


class ErrorCode(IntEnum):
    """control_msgs/action/FollowJointTrajectory Result.error_code."""

    SUCCESSFUL = 0
    INVALID_GOAL = -1
    INVALID_JOINTS = -2
    OLD_HEADER_TIMESTAMP = -3
    PATH_TOLERANCE_VIOLATED = -4
    GOAL_TOLERANCE_VIOLATED = -5


class GoalStatus(str, Enum):
    """The terminal state of the action goal."""

    SUCCEEDED = "succeeded"
    ABORTED = "aborted"
    CANCELED = "canceled"


@dataclass(frozen=True)
class GoalResult:
    status: GoalStatus
    error_code: ErrorCode
    error_string: str = ""


@dataclass(frozen=True)
class GoalData:
    """One FollowJointTrajectory goal as plain data (times in s)."""

    trajectory: RequestData
    path_tolerance: Sequence[JointToleranceData] = ()
    goal_tolerance: Sequence[JointToleranceData] = ()
    goal_time_tolerance: float = 0.0


@dataclass(frozen=True)
class GoalFeedback:
    """Desired, actual and error in the goal's joint order.

    ``desired`` (3, J) position, velocity, acceleration; ``actual`` and ``error`` (2, J)
    position and velocity, NaN where the feedback has not measured them.
    """

    joint_names: tuple[str, ...]
    desired: np.ndarray
    actual: np.ndarray
    error: np.ndarray


@dataclass
class _Goal:
    request_id: int
    joint_names: tuple[str, ...]        # the goal's order, for its feedback
    path: Tolerances
    goal: Tolerances
    goal_time: float
    cancel_requested: bool = False
    ending: GoalResult | None = None    # known, waiting for the robot to come to rest
    at_rest: float = -np.inf
    planned_end: float | None = None    # completed: checking the goal tolerance from then


@dataclass
class _Measured:
    time: float
    positions: np.ndarray               # (J,) configured order
    velocities: np.ndarray              # (J,), NaN when not measured


def goal_request(trajectory: RequestData, timing: str) -> RequestData:
    """The planner request of a goal's trajectory under ``goal_timing`` ``timing``."""
    points = list(trajectory.points)
    if timing == "retime":
        points = [PointData(point.positions) for point in points]
    elif timing == "keep":
        if points and not any(point.time_from_start for point in points):
            raise GoalError("trajectory.points: goal_timing is keep, but every "
                                "time_from_start is 0; give the timing, or set goal_timing "
                                "to retime")
        last = len(points) - 1
        points = [point if index in (0, last) else
                  PointData(point.positions, time_from_start=point.time_from_start)
                  for index, point in enumerate(points)]
    else:
        raise GoalError(f"goal_timing: {timing!r} is not one of {', '.join(GOAL_TIMINGS)}")
    return replace(trajectory, points=tuple(points))


def _invalid_code(reason: str) -> ErrorCode:
    """The code of a request the planner rejected, from its reason's field."""
    return ErrorCode.INVALID_JOINTS if reason.startswith("joint_names") else \
        ErrorCode.INVALID_GOAL


class FollowGoals:
    """The goals of one action server on one planner. Not thread-safe on its own: the
    node calls it from one callback group."""

    def __init__(self, planner: Planner, clock_offset: float = 0.0):
        self._planner = planner
        self._clock_offset = clock_offset
        self._goals: dict[int, _Goal] = {}
        self._results: list[tuple[int, GoalResult]] = []
        self._measured: _Measured | None = None

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self._planner.parameters.joint_names

    # ---- inputs ---------------------------------------------------------------------

    def submit(self, goal: GoalData, now: float) -> int:
        """Accept a goal; returns its request id (its result follows from ``results``)."""
        parameters = self._planner.parameters
        names, joints = self.joint_names, len(self.joint_names)
        try:
            joint_indices(goal.trajectory.joint_names, names, "joint_names")
            path = resolve_tolerances(goal.path_tolerance, names, default_tolerances(
                parameters.path_position_tolerance, joints), "path_tolerance")
            final = resolve_tolerances(goal.goal_tolerance, names, default_tolerances(
                parameters.goal_position_tolerance, joints), "goal_tolerance")
            if not np.isfinite(goal.goal_time_tolerance) or goal.goal_time_tolerance < 0:
                raise GoalError(f"goal_time_tolerance: must be ≥ 0 s, got "
                                    f"{goal.goal_time_tolerance!r}")
            request = goal_request(goal.trajectory, parameters.goal_timing)
        except InputError as error:
            request_id = self._planner.reject(str(error), now)
            code = ErrorCode.INVALID_JOINTS if isinstance(error, JointNamesError) \
                else ErrorCode.INVALID_GOAL
            self._results.append((request_id, GoalResult(GoalStatus.ABORTED, code, str(error))))
            return request_id
        goal_time = goal.goal_time_tolerance or parameters.goal_time_tolerance
        request_id = self._planner.submit(request, now)
        self._goals[request_id] = _Goal(request_id, tuple(goal.trajectory.joint_names), path,
                                        final, goal_time)
        return request_id

    def cancel(self, request_id: int, now: float) -> None:
        """The client's cancel: the smooth stop of ~/cancel, if the goal still runs."""
        goal = self._goals.get(request_id)
        if goal is None or goal.ending is not None:
            return
        goal.cancel_requested = True
        self._planner.cancel(now)

    def feedback(self, names: Sequence[str], positions: Sequence[float],
                 velocities: Sequence[float], now: float) -> None:
        """A measured joint state; ignored unless it covers every configured joint (the
        planner reports unusable feedback itself)."""
        try:
            order = joint_indices(names, self.joint_names, "feedback.name", allow_extra=True)
        except JointNamesError:
            return
        positions = np.asarray(positions, dtype=float)
        velocities = np.asarray(velocities, dtype=float)
        if len(positions) != len(names):
            return
        measured_velocities = velocities[order] if len(velocities) == len(names) \
            else np.full(len(order), np.nan)
        self._measured = _Measured(now, positions[order], measured_velocities)
        self._check_path(now)

    def observe(self, events: Sequence[OutcomeEvent], now: float) -> None:
        """The planner's outcome events (all of them: the node hands each over)."""
        for event in events:
            goal = self._goals.get(event.request_id)
            if goal is None or event.outcome is Outcome.PLANNED:
                continue
            if event.outcome is Outcome.REJECTED:
                self._finish(goal, GoalStatus.ABORTED, _invalid_code(event.reason),
                             event.reason)
            elif event.outcome is Outcome.COMPLETED:
                goal.planned_end = now
            elif event.outcome is Outcome.SUPERSEDED:
                self._finish(goal, GoalStatus.ABORTED, ErrorCode.INVALID_GOAL,
                             f"superseded: {event.reason}")
            else:                       # cancelled or aborted: result once at rest
                at_rest = event.values.get("at_rest_time")
                goal.at_rest = -np.inf if at_rest is None \
                    else float(at_rest) - self._clock_offset
                if goal.ending is None:
                    goal.ending = self._stopped_result(goal, event)

    # ---- outputs ------------------------------------------------------------------------

    def results(self, now: float) -> list[tuple[int, GoalResult]]:
        """Goals whose result is due now, each reported once."""
        for goal in list(self._goals.values()):
            if goal.ending is not None and goal.planned_end is None and now >= goal.at_rest:
                self._finish(goal, goal.ending.status, goal.ending.error_code,
                             goal.ending.error_string)
            elif goal.planned_end is not None:
                self._check_goal(goal, now)
        results, self._results = self._results, []
        return results

    def feedback_of(self, request_id: int, now: float) -> GoalFeedback | None:
        """Desired (the plan now), actual (the last feedback) and their error in the
        goal's joint order; None when nothing was commanded yet."""
        _, state = self._planner.commanded(now)
        goal = self._goals.get(request_id)
        if state is None or goal is None:
            return None
        actual = np.full((2, len(self.joint_names)), np.nan)
        if self._measured is not None:
            actual = np.stack([self._measured.positions, self._measured.velocities])
        order = np.array([list(self.joint_names).index(name) for name in goal.joint_names])
        desired = state[:3]
        return GoalFeedback(goal.joint_names, desired[:, order], actual[:, order],
                            (desired[:2] - actual)[:, order])

    # ---- internals --------------------------------------------------------------------

    def _finish(self, goal: _Goal, status: GoalStatus, code: ErrorCode, reason: str) -> None:
        del self._goals[goal.request_id]
        self._results.append((goal.request_id, GoalResult(status, code, reason)))

    @staticmethod
    def _stopped_result(goal: _Goal, event: OutcomeEvent) -> GoalResult:
        if event.outcome is Outcome.CANCELLED and goal.cancel_requested:
            return GoalResult(GoalStatus.CANCELED, ErrorCode.SUCCESSFUL, event.reason)
        if event.outcome is Outcome.CANCELLED:     # ~/cancel, or another request's abort
            return GoalResult(GoalStatus.ABORTED, ErrorCode.INVALID_GOAL, event.reason)
        return GoalResult(GoalStatus.ABORTED, ErrorCode.PATH_TOLERANCE_VIOLATED, event.reason)

    def _error(self, now: float) -> np.ndarray | None:
        """(3, J) desired minus the last feedback (NaN: not measured), or None."""
        _, state = self._planner.commanded(now)
        if state is None or self._measured is None:
            return None
        error = np.full((3, len(self.joint_names)), np.nan)
        error[0] = state[0] - self._measured.positions
        error[1] = state[1] - self._measured.velocities
        return error

    def _check_path(self, now: float) -> None:
        executing, _ = self._planner.commanded(now)
        goal = self._goals.get(executing)
        if goal is None or goal.ending is not None or not goal.path.checked:
            return
        error = self._error(now)
        violation = None if error is None else first_violation(
            goal.path, error, self.joint_names, "path_tolerance")
        if violation is not None:
            self._planner.abort(violation, now)

    def _check_goal(self, goal: _Goal, now: float) -> None:
        if not goal.goal.checked:
            self._finish(goal, GoalStatus.SUCCEEDED, ErrorCode.SUCCESSFUL, "")
            return
        measured = self._measured
        error = self._error(now) if measured is not None and \
            measured.time >= goal.planned_end else None
        violation = "goal_tolerance: no feedback since the planned end" if error is None \
            else first_violation(goal.goal, error, self.joint_names, "goal_tolerance")
        if violation is None:
            self._finish(goal, GoalStatus.SUCCEEDED, ErrorCode.SUCCESSFUL, "")
        elif now > goal.planned_end + goal.goal_time:
            self._finish(goal, GoalStatus.ABORTED, ErrorCode.GOAL_TOLERANCE_VIOLATED,
                         f"{violation} {goal.goal_time:g} s after the planned end")
