"""Per-joint path and goal tolerances of a FollowJointTrajectory goal, ROS-free.

As control_msgs/JointTolerance documents them: a value > 0 is the tolerance, 0 means the
default (the node's parameter), a negative value means no tolerance for that quantity.
A tolerance the goal does not list for a joint is the default too. Resolved tolerances
hold ``inf`` where nothing is checked.

What can be checked is what the feedback measures: sensor_msgs/JointState carries
positions and (optionally) velocities, never accelerations, so an acceleration tolerance
is accepted and reported but has nothing to compare with, as in joint_trajectory_controller
on hardware without an acceleration state interface.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..core.errors import InputError

QUANTITIES = ("position", "velocity", "acceleration")


class GoalError(InputError):
    """A FollowJointTrajectory goal field that cannot be used (its tolerances, its timing)."""


@dataclass(frozen=True)
class JointToleranceData:
    """One control_msgs/JointTolerance as plain data."""

    name: str
    position: float = 0.0
    velocity: float = 0.0
    acceleration: float = 0.0


@dataclass(frozen=True)
class Tolerances:
    """(3, J) position, velocity, acceleration tolerances in the configured joint order;
    ``inf`` where a quantity is not checked."""

    table: np.ndarray

    @classmethod
    def unchecked(cls, num_joints: int) -> "Tolerances":
        return cls(np.full((3, num_joints), np.inf))

    @property
    def checked(self) -> bool:
        return bool(np.isfinite(self.table).any())


def default_tolerances(position: float, num_joints: int) -> Tolerances:
    """The node's default: ``position`` for every joint (0: not checked), no velocity or
    acceleration tolerance."""
    table = np.full((3, num_joints), np.inf)
    if position > 0:
        table[0] = position
    return Tolerances(table)


def resolve_tolerances(given: Sequence[JointToleranceData], joint_names: Sequence[str],
                       defaults: Tolerances, field: str) -> Tolerances:
    """The goal's tolerances over ``defaults``; GoalError naming ``field[i]``."""
    table = defaults.table.copy()
    seen: list[str] = []
    for index, tolerance in enumerate(given):
        if tolerance.name not in joint_names:
            raise GoalError(f"{field}[{index}].name: unknown joint {tolerance.name!r} "
                                f"(configured: {', '.join(joint_names)})")
        if tolerance.name in seen:
            raise GoalError(f"{field}[{index}].name: joint {tolerance.name!r} is "
                                f"listed twice")
        seen.append(tolerance.name)
        joint = list(joint_names).index(tolerance.name)
        for order, quantity in enumerate(QUANTITIES):
            value = getattr(tolerance, quantity)
            if not math.isfinite(value):
                raise GoalError(f"{field}[{index}].{quantity}: must be finite, "
                                    f"got {value!r}")
            if value > 0:
                table[order, joint] = value
            elif value < 0:
                table[order, joint] = np.inf
    return Tolerances(table)


def first_violation(tolerances: Tolerances, error: np.ndarray, joint_names: Sequence[str],
                    field: str) -> str | None:
    """The first quantity outside its tolerance, in words, or None.

    ``error`` (3, J) desired minus actual, NaN where the feedback does not measure it.
    """
    magnitude = np.abs(error)
    over = np.isfinite(magnitude) & (magnitude > tolerances.table)
    if not over.any():
        return None
    order, joint = np.argwhere(over)[0]
    return (f"{field}: joint {joint_names[joint]!r} {QUANTITIES[order]} error "
            f"{magnitude[order, joint]:.6g} beyond {tolerances.table[order, joint]:g}")
