"""The joint-name rules, once: for the nodes' joint_names parameters, case files, requests,
feedback and the gantry's commands."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ..core.errors import JointNamesError
from .parameter_schema import ParameterError


def joint_names_problem(names: Sequence[str]) -> tuple[str, str] | None:
    """The first thing wrong with a list of joint names as (where, problem), or None.

    A usable list names at least one joint, none blank, none twice. ``where`` is "" (the
    list) or "[i]" (its i-th name), to follow the caller's field name.
    """
    names = list(names)
    if not names:
        return "", "must name at least one joint"
    for index, name in enumerate(names):
        if not name.strip():
            return f"[{index}]", "must not be empty"
        if name in names[:index]:
            return "", f"{name!r} is listed twice"
    return None


def check_joint_names(names: tuple[str, ...]) -> None:
    """ParameterError unless the joint_names parameter follows the joint-name rules."""
    problem = joint_names_problem(names)
    if problem:
        raise ParameterError(f"joint_names{problem[0]}: {problem[1]}")


def joint_indices(names: Sequence[str], configured: Sequence[str], field: str,
                  allow_extra: bool = False) -> np.ndarray:
    """(J,) index into ``names`` of each configured joint, or JointNamesError.

    ``allow_extra``: ``names`` may list joints beyond the configured ones (a robot's
    full sensor_msgs/JointState), which are ignored.
    """
    names = list(names)
    problem = joint_names_problem(names)
    if problem:
        raise JointNamesError(f"{field}{problem[0]}: {problem[1]} "
                              f"(configured: {', '.join(configured)})")
    if not allow_extra:
        unknown = [name for name in names if name not in configured]
        if unknown:
            raise JointNamesError(f"{field}: unknown joint {unknown[0]!r} "
                                f"(configured: {', '.join(configured)})")
    missing = [name for name in configured if name not in names]
    if missing:
        raise JointNamesError(f"{field}: joint {missing[0]!r} is missing")
    return np.array([names.index(name) for name in configured])
