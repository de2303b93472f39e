"""Per-joint kinematic limits and how close a trajectory comes to them."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import PlanningError
from .inputs import per_joint
from .trajectory import Trajectory

QUANTITIES = ("velocity", "acceleration", "jerk")


@dataclass(frozen=True)
class Limits:
    """Maximum |velocity|, |acceleration| and |jerk|: scalars or one value per joint."""

    velocity: object
    acceleration: object
    jerk: object

    def per_joint(self, num_joints: int) -> np.ndarray:
        """(3, J) limits, each finite and positive."""
        table = np.stack([per_joint(getattr(self, name), num_joints, f"limits.{name}")
                          for name in QUANTITIES])
        for name, row in zip(QUANTITIES, table):
            if np.any(row <= 0):
                raise PlanningError(f"limits.{name}: must be positive, got {row.min():g}")
        return table


def peak_ratios(trajectory: Trajectory, limits: Limits) -> np.ndarray:
    """(3, J) exact peak / limit ratios (velocity, acceleration, jerk); ≤ 1 is within."""
    return trajectory.peaks().as_array() / limits.per_joint(trajectory.num_joints)
