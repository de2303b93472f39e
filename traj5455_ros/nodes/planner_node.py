"""The planner node ``traj5455_planner`` (executable ``planner``): a thin shell around
``runtime.planner.Planner``.

Interfaces (~ is the node's namespace):

* sub ``~/via_points`` (trajectory_msgs/JointTrajectory): a request;
* sub ``<feedback_topic>`` (sensor_msgs/JointState, sensor-data QoS): feedback;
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

Threads: a MultiThreadedExecutor with three callback groups — the stream timer alone in
one (it never waits behind another callback, and hands the publication of plans and
outcomes to a guard condition), ``~/plan`` in another (it blocks until the plan is
ready, up to ``PLAN_SERVICE_TIMEOUT`` s, while the stream keeps its rate), everything
else in a third, spun off the main thread (``spin.py``: Ctrl-C must not interrupt it).
Planning itself runs in the worker (a separate process by default), never on an executor
thread. The runtime takes one lock for every call.
"""

from __future__ import annotations

import sys

from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, qos_profile_sensor_data
from rcl_interfaces.msg import SetParametersResult
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

from ..common.parameter_schema import ParameterError
from ..core.errors import FeedbackError
from ..runtime.outcome import Outcome
from ..runtime.parameters import PLANNER_PARAMETERS, PlannerParameters
from ..runtime.planner import Planner
from . import conversions, spin

try:        # control_msgs is not among the pip wheels: the action is optional
    from .follow_joint_trajectory import FollowJointTrajectoryServer
except ImportError as missing:
    FollowJointTrajectoryServer = None
    _ACTION_MISSING = str(missing)

NODE_NAME = "traj5455_planner"
PLAN_SERVICE_TIMEOUT = 30.0     # s a ~/plan call waits for its plan
DIAGNOSTICS_PERIOD = 1.0        # s
_OUTCOME_DEPTH = 100            # outcomes are events: keep a burst of them for slow readers


class PlannerNode(Node):
    def __init__(self, **node_options):
        super().__init__(NODE_NAME, **node_options)
        self._epoch = conversions.ClockEpoch(self.get_clock().now().nanoseconds)
        values = conversions.declare_parameters(self, PLANNER_PARAMETERS)
        parameters = PlannerParameters.from_values(values)
        # outcome times in ROS time seconds, as the plan and stream stamps
        self._planner = Planner(parameters, clock_offset=self._epoch.epoch_ns / 1e9)

        stream_group = MutuallyExclusiveCallbackGroup()
        plan_group = MutuallyExclusiveCallbackGroup()
        control_group = MutuallyExclusiveCallbackGroup()
        self._stream_publisher = self.create_publisher(JointTrajectory, "~/joint_trajectory", 10)
        self._plan_publisher = self.create_publisher(
            JointTrajectory, "~/planned_trajectory",
            QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
        self._outcome_publisher = self.create_publisher(DiagnosticStatus, "~/outcome",
                                                        _OUTCOME_DEPTH)
        self._diagnostics_publisher = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.create_subscription(JointTrajectory, "~/via_points", self._on_via_points, 10,
                                 callback_group=control_group)
        self.create_subscription(JointState, parameters.feedback_topic, self._on_feedback,
                                 qos_profile_sensor_data, callback_group=control_group)
        self.create_service(Trigger, "~/plan", self._on_plan, callback_group=plan_group)
        self.create_service(Trigger, "~/run_cycle", self._on_run_cycle,
                            callback_group=plan_group)
        self.create_service(Trigger, "~/cancel", self._on_cancel, callback_group=control_group)
        self.create_timer(parameters.period, self._on_stream_timer, callback_group=stream_group)
        # plans (thousands of points) and events are published off the stream's thread
        self._publication = self.create_guard_condition(self._publish_events,
                                                        callback_group=control_group)
        self.create_timer(DIAGNOSTICS_PERIOD, self._on_diagnostics_timer,
                          callback_group=control_group)
        self._follow = None
        if FollowJointTrajectoryServer is None:
            self.get_logger().warning(f"~/follow_joint_trajectory is off: {_ACTION_MISSING}")
        else:
            self._follow = FollowJointTrajectoryServer(self, self._planner, self._epoch)
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self.get_logger().info(
            f"planning {', '.join(parameters.joint_names)} with {parameters.method} "
            f"({parameters.worker} worker), streaming at {parameters.publish_rate:g} Hz")

    def close(self) -> None:
        """Stop the planning worker."""
        if self._follow is not None:
            self._follow.destroy()
        self._planner.close()

    def _now(self) -> float:
        return self._epoch.seconds(self.get_clock().now().nanoseconds)

    # ---- callbacks ----------------------------------------------------------------------

    def _on_via_points(self, message: JointTrajectory) -> None:
        self._planner.submit(conversions.request_data(message), self._now())
        self._publish_events()

    def _on_feedback(self, message: JointState) -> None:
        try:
            self._planner.feedback(*conversions.joint_state_values(message), self._now())
            if self._follow is not None:
                self._follow.feedback(message, self._now())
        except FeedbackError as error:
            self.get_logger().warning(f"ignoring feedback: {error}", throttle_duration_sec=5.0)

    def _on_plan(self, request: Trigger.Request, response: Trigger.Response):
        return self._planning_response(self._planner.plan_via_points(self._now()), response)

    def _on_run_cycle(self, request: Trigger.Request, response: Trigger.Response):
        return self._planning_response(self._planner.run_cycle(self._now()), response)

    def _planning_response(self, request_id: int, response: Trigger.Response):
        """Wait for the request's planning to end; say how it ended."""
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
        response.success = True
        self._publish_events()
        return response

    def _on_stream_timer(self) -> None:
        for setpoints in self._planner.tick(self._now()):
            self._stream_publisher.publish(conversions.joint_trajectory(setpoints, self._epoch))
        if self._planner.has_news():
            self._publication.trigger()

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


def main(args=None) -> int:
    """Run the node until Ctrl-C or SIGTERM; 1 on unusable parameters (no traceback)."""
    return spin.run_node(NODE_NAME, PlannerNode, lambda: MultiThreadedExecutor(num_threads=3),
                         args, before_shutdown=PlannerNode.close)


if __name__ == "__main__":
    sys.exit(main())
