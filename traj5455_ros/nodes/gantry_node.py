"""``traj5455_gantry``: the simulated gantry as a ROS 2 node (executable ``traj5455_gantry``).

Subscribes to the planner's stream (``traj5455_planner/joint_trajectory``, remappable) and
takes each message's first point as the position command; publishes ``joint_states`` and
``~/end_effector_acceleration`` at ``state_rate``. The plant is
``simulation.gantry_model.GantryModel``; its parameters are declared from
``simulation.gantry_parameters.GANTRY_PARAMETERS``.

The model is stepped from a timer, but how many steps to run is computed from the clock
(``simulation.step_clock``): a late timer callback runs the steps it missed, so simulated time
keeps pace with the clock and each state is stamped with the time it is for.
"""

from __future__ import annotations

import sys

from geometry_msgs.msg import AccelStamped
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.time import Time
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory

from ..simulation.gantry_command import CommandRefused, gantry_command
from ..simulation.gantry_parameters import GANTRY_PARAMETERS, GantryNodeParameters
from ..simulation.step_clock import StepClock
from . import spin
from .conversions import declare_parameters, duration_seconds
from .gantry_conversions import LINEAR_AXES, end_effector_message, joint_state_message

NODE_NAME = "traj5455_gantry"
COMMAND_TOPIC = "traj5455_planner/joint_trajectory"
STATE_TOPIC = "joint_states"
END_EFFECTOR_TOPIC = "~/end_effector_acceleration"
QUEUE_DEPTH = 10
# A throttled warning repeats at most this often, so a misconfigured publisher at 100 Hz
# cannot flood the log.
WARNING_PERIOD = 2.0
# A gap longer than this (a suspended process, a clock jump) is skipped rather than
# replayed: replaying minutes of steps in one callback would stall the executor.
MAX_CATCH_UP_SECONDS = 1.0


class GantryNode(Node):
    """Holds the plant, the newest command, and the step clock."""

    def __init__(self, **node_options) -> None:
        super().__init__(NODE_NAME, **node_options)
        self.settings = GantryNodeParameters.from_values(
            declare_parameters(self, GANTRY_PARAMETERS))
        self.model = self.settings.make_model()
        self._step_clock = StepClock(
            self.settings.step_ns, max(1, round(MAX_CATCH_UP_SECONDS * self.settings.state_rate)))
        self._published = False
        self._command = None          # newest accepted command, applied at the next step
        self._state_publisher = self.create_publisher(JointState, STATE_TOPIC, QUEUE_DEPTH)
        self._end_effector_publisher = self.create_publisher(
            AccelStamped, END_EFFECTOR_TOPIC, QUEUE_DEPTH)
        self.create_subscription(JointTrajectory, COMMAND_TOPIC, self._on_command, QUEUE_DEPTH)
        self.create_timer(self.settings.step, self._on_timer)
        if self.settings.num_joints > LINEAR_AXES:
            self.get_logger().warning(
                f"{END_EFFECTOR_TOPIC} carries the first {LINEAR_AXES} joints only "
                f"({', '.join(self.settings.joint_names[:LINEAR_AXES])})")
        self.get_logger().info(
            f"simulating joints {', '.join(self.settings.joint_names)} at "
            f"{self.settings.state_rate:g} Hz from {list(self.settings.initial_positions)}; "
            f"commands on {self.resolve_topic_name(COMMAND_TOPIC)}")

    def _on_command(self, message: JointTrajectory) -> None:
        try:
            self._command = gantry_command(
                message.joint_names, [point.positions for point in message.points],
                [duration_seconds(point.time_from_start) for point in message.points],
                self.settings.joint_names)
        except CommandRefused as refusal:
            self.get_logger().warning(f"ignoring a command: {refusal}; holding the last one",
                                      throttle_duration_sec=WARNING_PERIOD)

    def _on_timer(self) -> None:
        resets = self._step_clock.resets
        due = self._step_clock.due(self.get_clock().now().nanoseconds)
        if self._step_clock.resets != resets:
            self.get_logger().warning(
                "the clock jumped (backwards, or more than "
                f"{MAX_CATCH_UP_SECONDS:g} s ahead); continuing from the current state",
                throttle_duration_sec=WARNING_PERIOD)
        if due == 0 and self._published:
            return
        for _ in range(due):
            state = self.model.step(self._command)
            self._command = None      # the model holds it; counted once if clamped
            if state.clamped.any():
                self.get_logger().warning(
                    "command clamped to the position limits on joint(s) "
                    + ", ".join(name for name, hit in zip(self.settings.joint_names,
                                                          state.clamped) if hit),
                    throttle_duration_sec=WARNING_PERIOD)
        stamp = Time(nanoseconds=self._step_clock.time_ns(),
                     clock_type=self.get_clock().clock_type).to_msg()
        state = self.model.measured_state
        self._state_publisher.publish(joint_state_message(state, self.settings.joint_names, stamp))
        self._end_effector_publisher.publish(
            end_effector_message(state, self.settings.frame_id, stamp))
        self._published = True


def main(args: list[str] | None = None) -> int:
    """Run the node until Ctrl-C or SIGTERM; 1 on unusable parameters (no traceback)."""
    return spin.run_node(NODE_NAME, GantryNode, SingleThreadedExecutor, args)


if __name__ == "__main__":
    sys.exit(main())
