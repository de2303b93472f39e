"""The node parameter schema: one ``ParameterSpec`` per parameter (name, type, default,
range, description), the check of a set of values against it, and its README table.

Every node declares its parameters this way (the planner in ``runtime.parameters``, the
gantry simulator in ``simulation.gantry_parameters``); the node layer declares them to ROS
from the same specs.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from ..core.errors import InputError


class ParameterError(InputError):
    """A parameter value that cannot be used; the message names the parameter."""


@dataclass(frozen=True)
class ParameterSpec:
    """One node parameter. ``kind``: "string", "string[]", "double", "double[]", "integer".

    ``minimum``/``maximum`` bound a scalar (inclusive, declared to ROS as its range) or
    every element of an array (checked here; ROS has no ranges for arrays).
    """

    name: str
    kind: str
    default: object
    description: str
    minimum: float | None = None
    maximum: float | None = None
    choices: tuple[str, ...] = ()
    read_only: bool = False

    @property
    def constraints(self) -> str:
        """The range or choices in words (the descriptor's additional_constraints)."""
        words = []
        if self.choices:
            words.append("one of " + ", ".join(self.choices))
        if self.minimum is not None and self.maximum is not None:
            each = "each " if self.kind.endswith("[]") else ""
            words.append(f"{each}in [{self.minimum:g}, {self.maximum:g}]")
        if self.read_only:
            words.append("read-only (set at start-up)")
        return "; ".join(words)

    def check(self, value) -> object:
        """``value`` as this parameter's Python type (tuple for arrays), or ParameterError."""
        if self.kind.endswith("[]"):
            if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
                raise ParameterError(f"{self.name}: must be a list, got {value!r}")
            items = tuple(self._check_scalar(item, f"{self.name}[{index}]")
                          for index, item in enumerate(value))
            return items
        return self._check_scalar(value, self.name)

    def _check_scalar(self, value, field: str):
        kind = self.kind.rstrip("[]")
        if kind == "string":
            if not isinstance(value, str):
                raise ParameterError(f"{field}: must be a string, got {value!r}")
            if self.choices and value not in self.choices:
                raise ParameterError(
                    f"{field}: {value!r} is not one of {', '.join(self.choices)}")
            return value
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise ParameterError(f"{field}: must be a number, got {value!r}")
        if kind == "integer":
            if int(value) != value:
                raise ParameterError(f"{field}: must be an integer, got {value!r}")
            value = int(value)
        else:
            # an int beyond every float (a YAML file's 400 digits) is as unusable as inf
            value = float(value) if abs(value) <= sys.float_info.max else math.inf
            if not math.isfinite(value):
                raise ParameterError(f"{field}: must be finite, got {value!r}")
        if self.minimum is not None and not self.minimum <= value <= self.maximum:
            shown = f"{value:g}" if isinstance(value, float) else str(value)  # 400-digit ints
            raise ParameterError(
                f"{field}: {shown} is outside [{self.minimum:g}, {self.maximum:g}]")
        return value


def checked_values(specs: Mapping[str, ParameterSpec], values: Mapping[str, object] | None,
                   node: str) -> dict:
    """Every parameter of ``specs``: its default overridden by ``values``, each checked."""
    values = dict(values or {})
    unknown = sorted(set(values) - set(specs))
    if unknown:
        raise ParameterError(f"{unknown[0]}: not a parameter of the {node}")
    return {name: spec.check(values.get(name, spec.default)) for name, spec in specs.items()}


def one_or_per_joint(values: tuple[float, ...]) -> float | tuple[float, ...]:
    """A "one value for all joints, or one per joint" array parameter as the core and the
    gantry model take it: the single value itself, or the tuple."""
    return values[0] if len(values) == 1 else values


def markdown_table(specs: Sequence[ParameterSpec]) -> str:
    """A README table of a node's parameters, one row per spec in their order."""
    rows = ["| parameter | type | default | range / choices | description |",
            "|---|---|---|---|---|"]
    for spec in specs:
        rows.append(f"| `{spec.name}` | {spec.kind} | `{spec.default!r}` | "
                    f"{spec.constraints} | {spec.description} |")
    return "\n".join(rows)
