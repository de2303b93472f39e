"""The position command a stream message carries for the gantry, or why it carries none.

A stream message (trajectory_msgs/JointTrajectory, here as its plain fields) commands the
gantry with its first point ahead of its stamp (time_from_start > 0), or its last point
when none is: the planner's stream puts the state at the stamp first and the setpoint due
next after it (see ``runtime.stream``). Joints are matched by name, in any order; the
message must list exactly the gantry's joints, since a partial command would leave
coordinated axes on an old set-point. A message that cannot be used is refused as a whole
with the reason, and the gantry keeps its previous command.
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


def command_point(times_from_start: Sequence[float]) -> int | None:
    """Index of the point that commands the gantry: the first one ahead of the message's
    stamp, else the last one; None for a message without points."""
    if not len(times_from_start):
        return None
    ahead = [index for index, offset in enumerate(times_from_start) if offset > 0]
    return ahead[0] if ahead else len(times_from_start) - 1


def gantry_command(message_joints: Sequence[str], points: Sequence[Sequence[float]],
                   times_from_start: Sequence[float],
                   joint_names: Sequence[str]) -> np.ndarray:
    """(J,) positions in ``joint_names`` order from a message's joint names and points.

    ``points`` are the points' positions in ``message_joints`` order, ``times_from_start``
    their offsets from the stamp in s (``command_point`` picks the command). Raises
    CommandRefused for unknown, missing or repeated joints, a length mismatch, or a
    non-finite position.
    """
    try:
        order = joint_indices(message_joints, joint_names, "joint_names")
    except JointNamesError as error:
        raise CommandRefused(str(error)) from None
    index = command_point(times_from_start)
    if index is None:
        raise CommandRefused("points: empty; the first point ahead is the command")
    positions = np.array(points[index], dtype=float)
    if positions.shape != (len(message_joints),):
        raise CommandRefused(f"points[{index}].positions: need {len(message_joints)} values "
                             f"(one per joint in joint_names), got {positions.size}")
    for name, value in zip(message_joints, positions):
        if not math.isfinite(value):
            raise CommandRefused(f"points[{index}].positions: joint {name!r} is {value}")
    return positions[order]
