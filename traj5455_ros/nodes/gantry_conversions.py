"""The gantry simulator's messages: its measured state as JointState and AccelStamped."""

from __future__ import annotations

from typing import Sequence

from builtin_interfaces.msg import Time
from geometry_msgs.msg import AccelStamped
from sensor_msgs.msg import JointState

from ..simulation.gantry_model import GantryState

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
