"""The planner node ``traj5455_planner`` (executable of the same name): a thin shell around
``runtime.planner.Planner``.

Interfaces (~ is the node's namespace):

* sub ``~/via_points`` (trajectory_msgs/JointTrajectory): a request;
* sub ``<feedback_topic>`` (sensor_msgs/JointState, sensor-data QoS): feedback, judged
  at its ``header.stamp``;
* srv ``~/plan`` (std_srvs/Trigger): plan and run the ``via_points`` parameter;
* srv ``~/run_cycle`` (std_srvs/Trigger): plan and run the repetitive task of the
  ``cycle_*`` parameters (``runtime/cycle.py``);
* srv ``~/cancel`` (std_srvs/Trigger): smooth stop (during a repetitive task: its
  slow-down from the next junction);
* action ``~/follow_joint_trajectory`` (control_msgs/FollowJointTrajectory), when
  control_msgs is installed (``follow_joint_trajectory.py``);
* pub ``~/joint_trajectory`` (JointTrajectory): the stream, every 1/publish_rate s;
* pub ``~/planned_trajectory`` (JointTrajectory, transient local, depth 1): each plan;
* pub ``~/outcome`` (diagnostic_msgs/DiagnosticStatus): request outcomes;
* pub ``/diagnostics`` (diagnostic_msgs/DiagnosticArray): node state at 1 Hz.

Threads: the stream is a thread of its own. While a request is open or a motion runs it
wakes ``FEEDBACK_POLLS_PER_TICK`` times per stream period on a grid of the node's clock
(``runtime.stream.PollSchedule``), takes the waiting feedback messages from the
subscription each time and, on the first wake-up after each grid time, ticks and
publishes; idle, it takes the feedback every ``IDLE_CHECK_PERIOD`` s or when an input
wakes it. Under simulated time it also takes ``/clock`` and sets the node's clock from it,
every ``SIM_CLOCK_POLL`` s of the wall clock: through the executor, a simulator's 1 kHz
/clock cost the node a whole core, idle (rclpy's two-thread executor dispatching each
message; ``benchmarks/bench_sim_clock.py``). It never waits behind a callback, and hands
the publication of plans and outcomes to a guard condition. Everything else (requests,
services, parameters, diagnostics) runs on a two-thread executor spun off the main thread
(``spin.py``: Ctrl-C must not interrupt it), ``~/plan`` and ``~/run_cycle`` beside the
rest because they wait for their plan (up to ``PLAN_SERVICE_TIMEOUT`` s). The action
server's goal, cancel and feedback callbacks share a group of their own; the feedback it
checks goal tolerances on is queued by the stream thread and checked on the action's timer
(``follow_joint_trajectory.py``), so a goal never slows the stream. Why
(``benchmarks/bench_node_timing.py``, the 2-core machine, gantry and a subscriber
running): every executor wake-up costs hundreds of microseconds of rclpy's Python, so
200 Hz feedback and a 100 Hz stream timer as callbacks used 18-26 % of a core idle and
queued the stream's ticks behind feedback. Planning itself runs in the worker (a separate
process by default), never on these threads. The runtime takes one lock for every call.
"""

from __future__ import annotations

import sys
import threading
import time

from rclpy.exceptions import NotInitializedException
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rclpy.time import Time
from rclpy.time_source import CLOCK_TOPIC
from rcl_interfaces.msg import SetParametersResult
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

from ..common.parameter_schema import ParameterError
from ..core.errors import FeedbackError
from ..runtime.outcome import Outcome
from ..runtime.parameters import PLANNER_PARAMETERS, PlannerParameters
from ..runtime.planner import Planner
from ..runtime.stream import PollSchedule
from ..runtime.supervision import measurement_time
from . import conversions, spin

try:        # control_msgs is not among the pip wheels: the action is optional
    from .follow_joint_trajectory import FollowJointTrajectoryServer
except ImportError as missing:
    FollowJointTrajectoryServer = None
    _ACTION_MISSING = str(missing)

NODE_NAME = "traj5455_planner"
PLAN_SERVICE_TIMEOUT = 30.0     # s a ~/plan call waits for its plan
DIAGNOSTICS_PERIOD = 1.0        # s
# s the GIL may stay with another thread before the stream's gets it (Python's default,
# 5 ms, is half a period at 100 Hz)
GIL_SWITCH_INTERVAL = 0.0005
# s between the idle stream thread's checks for work no input announced (e.g. feedback
# timing out): inputs wake it at once
IDLE_CHECK_PERIOD = 0.1
# s of the wall clock between the stream thread's takes of /clock under simulated time
SIM_CLOCK_POLL = 0.001
# feedback is judged within 1/(publish_rate * this) s of its arrival while moving
FEEDBACK_POLLS_PER_TICK = 4
# outcomes are events too: a whole burst of requests' (planned, then a final one each)
_OUTCOME_DEPTH = 2 * conversions.REQUEST_QUEUE_DEPTH


class PlannerNode(Node):
    def __init__(self, **node_options):
        super().__init__(NODE_NAME, **node_options)
        self._epoch = conversions.ClockEpoch(self.get_clock().now().nanoseconds)
        values = conversions.declare_parameters(self, PLANNER_PARAMETERS)
        parameters = PlannerParameters.from_values(values)
        # outcome times in ROS time seconds, as the plan and stream stamps
        self._planner = Planner(parameters, clock_offset=self._epoch.epoch_ns / 1e9)

        self._stream_publisher = self.create_publisher(JointTrajectory, "~/joint_trajectory", 10)
        self._plan_publisher = self.create_publisher(
            JointTrajectory, "~/planned_trajectory",
            QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
        self._outcome_publisher = self.create_publisher(DiagnosticStatus, "~/outcome",
                                                        _OUTCOME_DEPTH)
        self._diagnostics_publisher = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.create_subscription(JointTrajectory, "~/via_points", self._on_via_points,
                                 conversions.REQUEST_QOS)
        # feedback is taken by the stream thread, never dispatched by the executor: a node
        # of its own that nothing spins holds the subscription (rclpy's wait_for_message
        # takes messages the same way)
        self._feedback_node = Node(f"{self.get_name()}_feedback",
                                   namespace=self.get_namespace(), context=self.context,
                                   start_parameter_services=False, enable_rosout=False)
        self._feedback = self._feedback_node.create_subscription(
            JointState, parameters.feedback_topic, lambda _: None, qos_profile_sensor_data)
        # /clock the same way, with the QoS of rclpy's TimeSource; the TimeSource's own
        # subscription leaves the executor (_keep_clock_off_the_executor)
        self._clock_subscription = self._feedback_node.create_subscription(
            Clock, CLOCK_TOPIC, lambda _: None,
            QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
        self._keep_clock_off_the_executor()
        # ~/plan waits for its plan: beside the other callbacks, not in front of them
        self.create_service(Trigger, "~/plan", self._on_plan,
                            callback_group=MutuallyExclusiveCallbackGroup())
        # ~/run_cycle waits for its plan too
        self.create_service(Trigger, "~/run_cycle", self._on_run_cycle,
                            callback_group=MutuallyExclusiveCallbackGroup())
        self.create_service(Trigger, "~/cancel", self._on_cancel)
        # plans (thousands of points) and events are published off the stream's thread
        self._publication = self.create_guard_condition(self._publish_events)
        self.create_timer(DIAGNOSTICS_PERIOD, self._on_diagnostics_timer)
        self._stream_failure: BaseException | None = None
        self._stream_failed = self.create_guard_condition(self._raise_stream_failure)
        self._streaming = True
        self._wake = threading.Event()       # an input arrived: the stream may have work
        self._stream_thread = threading.Thread(target=self._stream, name="stream",
                                               args=(parameters.period,))
        # Started by the executor's first callback, not here: a Ctrl-C while the node is
        # being built leaves no node to close, and a thread nobody stops would keep the
        # interpreter from exiting.
        self._stream_start_lock = threading.Lock()
        self._stream_starter = self.create_timer(0.0, self._start_stream)
        self._follow = None
        if FollowJointTrajectoryServer is None:
            self.get_logger().warning(f"~/follow_joint_trajectory is off: {_ACTION_MISSING}")
        else:
            self._follow = FollowJointTrajectoryServer(self, self._planner, self._epoch,
                                                       on_input=self._on_action_input)
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self.get_logger().info(
            f"planning {', '.join(parameters.joint_names)} with {parameters.method} "
            f"({parameters.worker} worker), streaming at {parameters.publish_rate:g} Hz")

    def close(self) -> None:
        """Stop the stream thread, the action server and the planning worker."""
        with self._stream_start_lock:
            self._streaming = False
        self._wake.set()
        if self._stream_thread.ident is not None:
            self._stream_thread.join()
        self._feedback_node.destroy_node()
        if self._follow is not None:
            self._follow.destroy()
        self._planner.close()

    def _now(self) -> float:
        return self._epoch.seconds(self.get_clock().now().nanoseconds)

    # ---- callbacks ----------------------------------------------------------------------

    def _on_via_points(self, message: JointTrajectory) -> None:
        self._planner.submit(conversions.request_data(message), self._now())
        self._wake.set()
        self._publish_events()

    def _on_feedback(self, message: JointState) -> None:
        try:
            names, positions, stamp = conversions.joint_state_values(message, self._epoch)
            self._planner.feedback(names, positions, self._now(), stamp)
            if self._follow is not None:      # queued: checked on the action's timer
                self._follow.feedback(names, message.position, message.velocity,
                                      measurement_time(stamp, self._now()))
        except FeedbackError as error:
            self.get_logger().warning(f"ignoring feedback: {error}", throttle_duration_sec=5.0)

    def _on_plan(self, request: Trigger.Request, response: Trigger.Response):
        return self._planning_response(self._planner.plan_via_points(self._now()), response)

    def _on_run_cycle(self, request: Trigger.Request, response: Trigger.Response):
        return self._planning_response(self._planner.run_cycle(self._now()), response)

    def _planning_response(self, request_id: int, response: Trigger.Response):
        """Wait for the request's planning to end; say how it ended."""
        self._wake.set()
        self._publish_events()
        event = self._planner.wait_for_planning(request_id, PLAN_SERVICE_TIMEOUT)
        if event is None:
            response.success = False
            response.message = (f"request {request_id}: still planning after "
                                f"{PLAN_SERVICE_TIMEOUT:g} s; its outcome will follow on "
                                f"~/outcome")
        elif event.outcome is Outcome.PLANNED:
            response.success = True
            response.message = (f"request {request_id} planned: total time "
                                f"{event.values['total_time']} s, compute time "
                                f"{event.values['compute_time']} s"
                                + (f" ({event.reason})" if event.reason else ""))
        else:
            response.success = False
            response.message = f"request {request_id} {event.outcome.value}: {event.reason}"
        return response

    def _on_cancel(self, request: Trigger.Request, response: Trigger.Response):
        response.message = self._planner.cancel(self._now())
        self._wake.set()
        response.success = True
        self._publish_events()
        return response

    def _on_action_input(self) -> None:
        self._wake.set()
        self._publication.trigger()     # a goal's events reach the server from there

    def _start_stream(self) -> None:
        # destroyed, not cancelled: under simulated time every clock update wakes the
        # executor for a cancelled timer that is due (13 % of a core at 1 kHz /clock)
        self.destroy_timer(self._stream_starter)
        with self._stream_start_lock:
            if self._streaming and self._stream_thread.ident is None:
                self._stream_thread.start()

    def _stream(self, period: float) -> None:
        """The stream thread until ``close``: while the runtime has work, it takes the
        feedback at each wake-up of the ``PollSchedule`` and ticks when that says so;
        otherwise it takes the feedback every ``IDLE_CHECK_PERIOD`` s (``SIM_CLOCK_POLL``
        under simulated time, whose clock it keeps) or when an input wakes it. A late tick
        is not made up for: each samples the plan at its time."""
        schedule = PollSchedule(period, FEEDBACK_POLLS_PER_TICK)
        try:
            while self._streaming:
                self._wake.clear()      # before the check: a later input sets it again
                simulated = self._take_clock()
                now = self._now()
                if not self._planner.needs_ticks(now):
                    self._take_feedback()
                    self._wake.wait(SIM_CLOCK_POLL if simulated else IDLE_CHECK_PERIOD)
                    continue
                if not (self._sleep_until(schedule.next_wake(now), simulated)
                        and self._streaming):
                    continue
                self._take_feedback()
                # one reading for both: read twice, a tick late by nearly a period could
                # be judged for one grid time and stamp the next (a stamp repeated)
                now = self._now()
                if schedule.tick_due(now):
                    self._tick(now)
        except NotInitializedException:
            pass                # the context was shut down under it
        except BaseException as error:  # noqa: BLE001 — raised again in the executor
            self._stream_failure = error
            self._stream_failed.trigger()

    def _sleep_until(self, wake: float, simulated: bool) -> bool:
        """Sleep until runtime time ``wake``; False if woken otherwise (shutdown, or
        simulated time went back or stopped being used). Simulated time comes from
        /clock, taken every ``SIM_CLOCK_POLL`` s; otherwise ROS time is the system time
        and a plain sleep waits as long (``Clock.sleep_until`` costs ~120-190 µs of CPU a
        call, 5-7 % of a core at 400 wake-ups a second; a plain sleep ~8 µs)."""
        if not simulated:
            remaining = wake - self._now()
            if remaining > 0:
                time.sleep(remaining)
            return True
        previous = self._now()
        while (now := self._now()) < wake:
            if now < previous or not (self._streaming and self._take_clock()):
                return False
            previous = now
            time.sleep(SIM_CLOCK_POLL)
        return True

    def _take_clock(self) -> bool:
        """Under simulated time, set the node's clock from the newest /clock message
        waiting; False when the node uses the system time."""
        clock = self.get_clock()
        if not clock.ros_time_is_active:
            return False
        waiting = list(_waiting_messages(self._clock_subscription))
        if waiting:
            clock.set_ros_time_override(Time.from_msg(waiting[-1].clock))
        return True

    def _keep_clock_off_the_executor(self) -> None:
        """Destroy the /clock subscription rclpy's TimeSource made on this node for
        ``use_sim_time`` (a start-up parameter: the node refuses to change it later, so
        none is made afterwards): the stream thread sets the clock instead."""
        for subscription in self.subscriptions:
            if subscription.topic_name == CLOCK_TOPIC:
                self.destroy_subscription(subscription)

    def _take_feedback(self) -> None:
        """Hand every feedback message waiting in the subscription to the runtime."""
        for message in _waiting_messages(self._feedback):
            self._on_feedback(message)

    def _tick(self, now: float) -> None:
        for setpoints in self._planner.tick(now):
            self._stream_publisher.publish(conversions.joint_trajectory(setpoints, self._epoch))
        if self._planner.has_news():
            self._publication.trigger()

    def _raise_stream_failure(self) -> None:
        raise self._stream_failure

    def _on_diagnostics_timer(self) -> None:
        now = self._now()
        status = self._planner.status(now)
        self._diagnostics_publisher.publish(conversions.diagnostic_array(
            [conversions.diagnostic_status(status.level, f"{self.get_name()}: planner",
                                           status.message, status.values)],
            self._epoch.time_msg(now)))

    def _publish_events(self) -> None:
        for plan in self._planner.take_plans():
            self._plan_publisher.publish(conversions.joint_trajectory(plan, self._epoch))
        events = self._planner.take_events()
        if self._follow is not None:
            self._follow.observe(events, self._now())
        for event in events:
            self._outcome_publisher.publish(conversions.outcome_status(event, self.get_name()))
            self.get_logger().info(f"request {event.request_id} {event.outcome.value}"
                                   + (f": {event.reason}" if event.reason else ""))

    def _check_parameters(self, parameters) -> SetParametersResult:
        try:
            self._planner.parameters.replace(conversions.parameter_values(parameters))
        except ParameterError as error:
            return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _apply_parameters(self, parameters) -> None:
        self._planner.update_parameters(
            self._planner.parameters.replace(conversions.parameter_values(parameters)))


def _waiting_messages(subscription):
    """Take the messages waiting in a subscription that no executor spins, oldest first
    (rclpy's wait_for_message takes them the same way)."""
    with subscription.handle:
        while (taken := subscription.handle.take_message(subscription.msg_type,
                                                         subscription.raw)) is not None:
            yield taken[0]


def main(args=None) -> int:
    """Run the node until Ctrl-C or SIGTERM; 1 on unusable parameters (no traceback)."""
    sys.setswitchinterval(GIL_SWITCH_INTERVAL)
    return spin.run_node(NODE_NAME, PlannerNode, lambda: MultiThreadedExecutor(num_threads=2),
                         args,
                         before_shutdown=PlannerNode.close)


if __name__ == "__main__":
    sys.exit(main())
