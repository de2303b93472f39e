"""Messages of the closed-loop demo: the gantry's state out, a request in, outcomes back.

The counterparts of ``conversions`` (the planner's side): the simulator's measured state
as JointState and AccelStamped, and for ``send_via_points`` a request as the
JointTrajectory the planner reads and its DiagnosticStatus outcomes as plain fields.
"""

from __future__ import annotations

from typing import Sequence

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import AccelStamped
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from ..runtime.request import RequestData
from ..simulation.gantry_model import GantryState
from .conversions import duration_msg

# AccelStamped has room for three linear axes: the first three joints are X, Y and Z.
LINEAR_AXES = 3


def joint_state_message(state: GantryState, joint_names: Sequence[str],
                        stamp: Time) -> JointState:
    """sensor_msgs/JointState of a measured state; effort is mass times acceleration."""
    message = JointState()
    message.header.stamp = stamp
    message.name = list(joint_names)
    message.position = state.position.tolist()
    message.velocity = state.velocity.tolist()
    message.effort = state.effort.tolist()
    return message


def end_effector_message(state: GantryState, frame_id: str, stamp: Time) -> AccelStamped:
    """geometry_msgs/AccelStamped: joints 0, 1, 2 as linear X, Y, Z (missing ones 0)."""
    message = AccelStamped()
    message.header.stamp = stamp
    message.header.frame_id = frame_id
    linear = state.end_effector_acceleration[:LINEAR_AXES].tolist()
    linear += [0.0] * (LINEAR_AXES - len(linear))
    message.accel.linear.x, message.accel.linear.y, message.accel.linear.z = linear
    return message


def request_message(data: RequestData) -> JointTrajectory:
    """The JointTrajectory that ``conversions.request_data`` reads back as ``data``."""
    message = JointTrajectory()
    message.joint_names = list(data.joint_names)
    message.points = [
        JointTrajectoryPoint(positions=[float(v) for v in point.positions],
                             velocities=[float(v) for v in point.velocities],
                             accelerations=[float(v) for v in point.accelerations],
                             time_from_start=duration_msg(point.time_from_start))
        for point in data.points]
    return message


def outcome_fields(status: DiagnosticStatus) -> tuple[str, dict[str, str]]:
    """The outcome word and the key/values of a planner's ~/outcome message."""
    return status.message, {pair.key: pair.value for pair in status.values}
