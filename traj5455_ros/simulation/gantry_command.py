"""The position command a stream message carries for the gantry, or why it carries none.

A stream message (trajectory_msgs/JointTrajectory, here as its plain fields) commands the
gantry with its first point: the planner's stream puts the setpoint due next there (see
``runtime.stream``). Joints are matched by name, in any order; the message must list
exactly the gantry's joints, since a partial command would leave coordinated axes on an
old set-point. A message that cannot be used is refused as a whole with the reason, and
the gantry keeps its previous command.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from ..common.joints import joint_indices
from ..core.errors import InputError, JointNamesError

__all__ = ["CommandRefused", "gantry_command"]


class CommandRefused(InputError):
    """A stream message the gantry ignores; the message names the field and the problem."""


def gantry_command(message_joints: Sequence[str], first_positions: Sequence[float] | None,
                   joint_names: Sequence[str]) -> np.ndarray:
    """(J,) positions in ``joint_names`` order from a message's joint names and first point.

    ``first_positions`` is the first point's positions in ``message_joints`` order (None:
    the message has no points). Raises CommandRefused for unknown, missing or repeated
    joints, a length mismatch, or a non-finite position.
    """
    try:
        order = joint_indices(message_joints, joint_names, "joint_names")
    except JointNamesError as error:
        raise CommandRefused(str(error)) from None
    if first_positions is None:
        raise CommandRefused("points: empty; the first point is the command")
    positions = np.array(first_positions, dtype=float)
    if positions.shape != (len(message_joints),):
        raise CommandRefused(f"points[0].positions: need {len(message_joints)} values (one "
                             f"per joint in joint_names), got {positions.size}")
    for name, value in zip(message_joints, positions):
        if not math.isfinite(value):
            raise CommandRefused(f"points[0].positions: joint {name!r} is {value}")
    return positions[order]
