"""The gantry simulator node's parameters, declared once: name, type, default, range, description.

``GANTRY_PARAMETERS`` is the single source, in the planner's format (``ParameterSpec`` of
``common.parameter_schema``): the node declares its ROS parameters from it,
``config/gantry.yaml`` and the README's table are checked against it, and
``GantryNodeParameters.from_values`` validates a set of values with it, naming the
parameter in every error. Defaults of the
physics are those of ``GantryParameters``, so the model and the node cannot disagree.

Every parameter is read-only: the plant's discretization is built once, at start-up.
Print the README table with ``python3 -m traj5455_ros.simulation.gantry_parameters``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from ..common.joints import check_joint_names
from ..common.parameter_schema import (ParameterError, ParameterSpec, checked_values,
                                      markdown_table, one_or_per_joint)
from .gantry_model import GantryModel, GantryParameterError, GantryParameters

_PHYSICS = GantryParameters()
_POSITIVE = dict(minimum=1e-9, maximum=1e9)
_NON_NEGATIVE = dict(minimum=0.0, maximum=1e9)
_POSITION = dict(minimum=-1e9, maximum=1e9)
_PER_AXIS = "one value for all joints or one per joint"

GANTRY_PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec("joint_names", "string[]", ["x", "y", "z"],
                  "Axes of the gantry; commands are matched to them by name. The first three "
                  "are the X, Y, Z of ~/end_effector_acceleration", read_only=True),
    ParameterSpec("initial_positions", "double[]", [0.0, 0.0, 0.0],
                  "Start position of each joint, at rest (m)", read_only=True, **_POSITION),
    ParameterSpec("state_rate", "double", 200.0,
                  "Model step and joint_states rate (Hz)", minimum=1.0, maximum=10000.0,
                  read_only=True),
    ParameterSpec("frame_id", "string", "base_link",
                  "Frame of the gantry axes, in the header of ~/end_effector_acceleration",
                  read_only=True),
    ParameterSpec("servo_bandwidth", "double[]", [_PHYSICS.servo_bandwidth],
                  f"Natural frequency of the closed servo loop, {_PER_AXIS} (rad/s)",
                  read_only=True, **_POSITIVE),
    ParameterSpec("servo_damping", "double[]", [_PHYSICS.servo_damping],
                  f"Damping ratio of the servo loop, {_PER_AXIS}", read_only=True,
                  **_POSITIVE),
    ParameterSpec("mode_frequency", "double[]", [_PHYSICS.mode_frequency],
                  f"Natural frequency of the end effector's flexible mode, {_PER_AXIS} (Hz)",
                  read_only=True, **_POSITIVE),
    ParameterSpec("mode_damping", "double[]", [_PHYSICS.mode_damping],
                  f"Damping ratio of the flexible mode, {_PER_AXIS}", read_only=True,
                  **_NON_NEGATIVE),
    ParameterSpec("rigid_joints", "string[]", [],
                  "Joints whose end effector is rigid (no flexible mode); empty: every joint "
                  "carries the mode", read_only=True),
    ParameterSpec("masses", "double[]", [_PHYSICS.masses],
                  f"Moving mass, {_PER_AXIS}; effort = mass * acceleration (kg)",
                  read_only=True, **_POSITIVE),
    ParameterSpec("position_min", "double[]", [],
                  f"Lower command limit, {_PER_AXIS}; empty: unlimited (m)", read_only=True,
                  **_POSITION),
    ParameterSpec("position_max", "double[]", [],
                  f"Upper command limit, {_PER_AXIS}; empty: unlimited (m)", read_only=True,
                  **_POSITION),
    ParameterSpec("noise_std", "double", _PHYSICS.noise_std,
                  "Standard deviation of the noise on measured positions (m)", read_only=True,
                  **_NON_NEGATIVE),
    ParameterSpec("velocity_noise_std", "double", _PHYSICS.velocity_noise_std,
                  "Standard deviation of the noise on measured velocities (m/s)",
                  read_only=True, **_NON_NEGATIVE),
    ParameterSpec("acceleration_noise_std", "double", _PHYSICS.acceleration_noise_std,
                  "Standard deviation of the noise on measured accelerations, axis and end "
                  "effector (m/s^2)", read_only=True, **_NON_NEGATIVE),
    ParameterSpec("seed", "integer", _PHYSICS.seed,
                  "Seed of the measurement noise (same seed, same noise)", read_only=True,
                  minimum=0, maximum=2**31 - 1),
)

SPECS: dict[str, ParameterSpec] = {spec.name: spec for spec in GANTRY_PARAMETERS}

# Per-joint arrays that may instead hold a single value for every joint; limits may be empty.
_BROADCAST = ("servo_bandwidth", "servo_damping", "mode_frequency", "mode_damping", "masses")
_OPTIONAL = ("position_min", "position_max")


@dataclass(frozen=True)
class GantryNodeParameters:
    """Validated values of every gantry node parameter (arrays as tuples)."""

    joint_names: tuple[str, ...]
    initial_positions: tuple[float, ...]
    state_rate: float
    frame_id: str
    servo_bandwidth: tuple[float, ...]
    servo_damping: tuple[float, ...]
    mode_frequency: tuple[float, ...]
    mode_damping: tuple[float, ...]
    rigid_joints: tuple[str, ...]
    masses: tuple[float, ...]
    position_min: tuple[float, ...]
    position_max: tuple[float, ...]
    noise_std: float
    velocity_noise_std: float
    acceleration_noise_std: float
    seed: int

    @classmethod
    def from_values(cls, values: Mapping[str, object] | None = None) -> "GantryNodeParameters":
        """Defaults overridden by ``values``; ParameterError naming what is wrong."""
        parameters = cls(**checked_values(SPECS, values, "gantry simulator"))
        parameters._check_joints()
        # The model checks what is left (damping > 0, limits ordered, start inside them).
        parameters.make_model()
        return parameters

    def _check_joints(self) -> None:
        check_joint_names(self.joint_names)
        joints = self.num_joints
        if len(self.initial_positions) != joints:
            raise ParameterError(
                f"initial_positions: need {joints} values (one per joint in joint_names), "
                f"got {len(self.initial_positions)}")
        for name in _BROADCAST + _OPTIONAL:
            allowed = (0, 1, joints) if name in _OPTIONAL else (1, joints)
            if len(getattr(self, name)) not in allowed:
                raise ParameterError(f"{name}: need {_PER_AXIS} ({joints}), "
                                     f"got {len(getattr(self, name))}")
        for index, name in enumerate(self.rigid_joints):
            if name not in self.joint_names:
                raise ParameterError(f"rigid_joints[{index}]: {name!r} is not in joint_names "
                                     f"({', '.join(self.joint_names)})")

    @property
    def num_joints(self) -> int:
        return len(self.joint_names)

    @property
    def step_ns(self) -> int:
        """The model step in whole nanoseconds, the resolution of ROS time stamps."""
        return round(1e9 / self.state_rate)

    @property
    def step(self) -> float:
        """The model step [s], exactly ``step_ns`` so model time and stamps agree."""
        return self.step_ns / 1e9

    def physics(self) -> GantryParameters:
        """The plant's parameters (single values broadcast to every joint by the model)."""
        rigid = set(self.rigid_joints)
        limits = {name: one_or_per_joint(getattr(self, name)) if getattr(self, name) else None
                  for name in _OPTIONAL}
        return GantryParameters(
            **{name: one_or_per_joint(getattr(self, name)) for name in _BROADCAST},
            mode_axes=tuple(j for j, name in enumerate(self.joint_names) if name not in rigid),
            noise_std=self.noise_std, velocity_noise_std=self.velocity_noise_std,
            acceleration_noise_std=self.acceleration_noise_std, seed=self.seed, **limits)

    def make_model(self) -> GantryModel:
        """A new plant at ``initial_positions``, stepping at ``state_rate``."""
        try:
            return GantryModel(self.physics(), np.array(self.initial_positions), self.step)
        except GantryParameterError as error:
            # The model's messages already name the field, which is the parameter's name.
            raise ParameterError(str(error)) from None


if __name__ == "__main__":
    print(markdown_table(GANTRY_PARAMETERS))
