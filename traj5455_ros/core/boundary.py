"""The kinematic state a trajectory starts or ends in."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .inputs import per_joint


@dataclass(frozen=True)
class BoundaryState:
    """Velocity, acceleration and jerk at one end of a trajectory.

    Each is a scalar (every joint) or one value per joint; the default is rest.
    """

    velocity: object = 0.0
    acceleration: object = 0.0
    jerk: object = 0.0

    def derivatives(self, num_joints: int, field: str) -> np.ndarray:
        """(3, J) array of velocity, acceleration and jerk; ``field`` names it in errors."""
        return np.stack([
            per_joint(self.velocity, num_joints, f"{field}.velocity"),
            per_joint(self.acceleration, num_joints, f"{field}.acceleration"),
            per_joint(self.jerk, num_joints, f"{field}.jerk"),
        ])
