"""Joint-name checks shared by the planner, the gantry and the nodes."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ..core.errors import PlanningError
from .parameter_schema import ParameterError


def check_joint_names(names: tuple[str, ...]) -> None:
    """At least one joint, none empty, none twice."""
    if not names:
        raise ParameterError("joint_names: must name at least one joint")
    for index, name in enumerate(names):
        if not name:
            raise ParameterError(f"joint_names[{index}]: must not be empty")
        if name in names[:index]:
            raise ParameterError(f"joint_names: {name!r} is listed twice")


def joint_indices(names: Sequence[str], configured: Sequence[str], field: str,
                  allow_extra: bool = False) -> np.ndarray:
    """(J,) index into ``names`` of each configured joint, or PlanningError.

    ``allow_extra``: ``names`` may list joints beyond the configured ones (a robot's
    full sensor_msgs/JointState), which are ignored.
    """
    names = list(names)
    if not names:
        raise PlanningError(f"{field}: empty; list the joints {', '.join(configured)}")
    for index, name in enumerate(names):
        if name in names[:index]:
            raise PlanningError(f"{field}: joint {name!r} is listed twice")
    if not allow_extra:
        unknown = [name for name in names if name not in configured]
        if unknown:
            raise PlanningError(f"{field}: unknown joint {unknown[0]!r} "
                                f"(configured: {', '.join(configured)})")
    missing = [name for name in configured if name not in names]
    if missing:
        raise PlanningError(f"{field}: joint {missing[0]!r} is missing")
    return np.array([names.index(name) for name in configured])
