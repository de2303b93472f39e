"""``~/follow_joint_trajectory`` (control_msgs/action/FollowJointTrajectory) on the planner
node: the only module that imports control_msgs. What goals mean and how they end is
``runtime.follow_goal``; this module converts messages and keeps the goal handles.

Every goal is accepted (the goal callback only checks that the node still runs): a goal
that cannot be executed ends with an aborted result whose error_code and error_string
say why, which a client reads, where a rejected goal would tell it nothing.

Threads: the execute callback is a coroutine that awaits its result future, so a goal
occupies no executor thread while it runs; one timer (``FEEDBACK_RATE``) publishes the
feedback of the running goals and completes the futures of the finished ones. Goal,
cancel and timer callbacks share one mutually exclusive group, so ``FollowGoals`` is
called from one thread at a time; the execute coroutine runs as an executor task (no
group), and outcome events come from the node's other groups, so every call into
``FollowGoals`` also holds one lock. Feedback arrives on the node's stream thread, which
must never wait behind that lock (a goal's result is sent under it): it only queues each
message (``feedback``), and the timer checks the queued ones against the path tolerances,
each at its measurement time, so a violation is acted on within 1/``FEEDBACK_RATE`` s.
"""

from __future__ import annotations

import math
import threading
from collections import deque

from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.task import Future
from trajectory_msgs.msg import JointTrajectoryPoint

from control_msgs.action import FollowJointTrajectory

from ..runtime.follow_goal import FollowGoals, GoalData, GoalStatus
from ..runtime.tolerances import JointToleranceData
from . import conversions

ACTION_NAME = "~/follow_joint_trajectory"
FEEDBACK_RATE = 20.0    # Hz: feedback of the running goal, and how soon a result is sent
# feedback messages queued between two timer calls, at most (the newest are kept): 1 kHz
# feedback for 0.5 s of a starved executor
FEEDBACK_BACKLOG = 500


def _tolerances(messages) -> tuple[JointToleranceData, ...]:
    return tuple(JointToleranceData(m.name, m.position, m.velocity, m.acceleration)
                 for m in messages)


def goal_data(goal: FollowJointTrajectory.Goal) -> GoalData:
    return GoalData(conversions.request_data(goal.trajectory),
                    _tolerances(goal.path_tolerance), _tolerances(goal.goal_tolerance),
                    conversions.duration_seconds(goal.goal_time_tolerance))


def _point(values, with_acceleration: bool) -> JointTrajectoryPoint:
    """A feedback point; unmeasured quantities (NaN) leave their field empty."""
    def field(row):
        return [] if any(math.isnan(v) for v in row) else [float(v) for v in row]
    point = JointTrajectoryPoint(positions=field(values[0]), velocities=field(values[1]))
    if with_acceleration:
        point.accelerations = field(values[2])
    return point


class FollowJointTrajectoryServer:
    """The action server of a planner node (``node._planner``, its clock epoch)."""

    def __init__(self, node, planner, epoch: conversions.ClockEpoch, on_input=lambda: None):
        """``on_input`` tells the node that the planner got an input (a goal, a cancel):
        its stream may have work, and its events (a goal rejected at once) wait to be
        published, and observed here."""
        self._node = node
        self._epoch = epoch
        self._on_input = on_input
        self._feedback = deque(maxlen=FEEDBACK_BACKLOG)
        self._goals = FollowGoals(planner, clock_offset=epoch.epoch_ns / 1e9)
        self._waiting: dict[int, tuple[object, Future]] = {}   # request id -> handle, result
        self._lock = threading.Lock()
        group = MutuallyExclusiveCallbackGroup()
        self._server = ActionServer(
            node, FollowJointTrajectory, ACTION_NAME, self._execute, callback_group=group,
            goal_callback=lambda goal: GoalResponse.ACCEPT,
            cancel_callback=self._on_cancel)
        self._handles: dict[bytes, int] = {}                    # goal uuid -> request id
        node.create_timer(1.0 / FEEDBACK_RATE, self._on_timer, callback_group=group)

    def feedback(self, names, positions, velocities, measured: float) -> None:
        """A feedback message measured at clock time ``measured``, queued for the timer
        (cheap and lock-free: called on the stream thread)."""
        self._feedback.append((names, positions, velocities, measured))

    def observe(self, events, now: float) -> None:
        """The planner's outcome events, as the node takes them for ~/outcome."""
        with self._lock:
            self._goals.observe(events, now)

    def destroy(self) -> None:
        self._server.destroy()

    async def _execute(self, goal_handle):
        done = Future()
        with self._lock:
            now = self._now()
            request_id = self._goals.submit(goal_data(goal_handle.request), now)
            self._handles[bytes(goal_handle.goal_id.uuid)] = request_id
            self._waiting[request_id] = (goal_handle, done)
            self._deliver(now)
        self._on_input()
        return await done

    def _on_cancel(self, goal_handle) -> CancelResponse:
        with self._lock:
            request_id = self._handles.get(bytes(goal_handle.goal_id.uuid))
            if request_id is None or request_id not in self._waiting:
                return CancelResponse.REJECT
            self._goals.cancel(request_id, self._now())
        self._on_input()
        return CancelResponse.ACCEPT

    def _on_timer(self) -> None:
        with self._lock:
            while self._feedback:
                self._goals.feedback(*self._feedback.popleft())
            now = self._now()
            self._deliver(now)
            running = [(goal_handle, self._goals.feedback_of(request_id, now))
                       for request_id, (goal_handle, _) in self._waiting.items()]
        for goal_handle, feedback in running:
            if feedback is None:
                continue
            message = FollowJointTrajectory.Feedback()
            message.header.stamp = self._epoch.time_msg(now)
            message.joint_names = list(feedback.joint_names)
            message.desired = _point(feedback.desired, True)
            message.actual = _point(feedback.actual, False)
            message.error = _point(feedback.error, False)
            goal_handle.publish_feedback(message)

    def _deliver(self, now: float) -> None:
        for request_id, result in self._goals.results(now):
            goal_handle, done = self._waiting.pop(request_id)
            self._handles.pop(bytes(goal_handle.goal_id.uuid), None)
            if result.status is GoalStatus.SUCCEEDED:
                goal_handle.succeed()
            elif result.status is GoalStatus.CANCELED:
                goal_handle.canceled()
            else:
                goal_handle.abort()
            done.set_result(FollowJointTrajectory.Result(
                error_code=int(result.error_code), error_string=result.error_string))

    def _now(self) -> float:
        return self._epoch.seconds(self._node.get_clock().now().nanoseconds)
