"""Conversion of user input to checked float arrays; errors name the field.

``as_float_array`` and ``per_joint`` raise a PlanningError by default; a caller outside
planning passes its own ``error`` class (the gantry model its GantryParameterError), and
``finite=False`` where an infinity means something (an open position limit).
"""

from __future__ import annotations

import numpy as np

from .errors import InputError, PlanningError


def as_float_array(value, field: str, error: type[InputError] = PlanningError,
                   finite: bool = True) -> np.ndarray:
    """``value`` as a float array, or ``error`` saying why it is not numeric (or finite)."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise error(f"{field}: must be numbers in a rectangular array") from None
    if finite and not np.all(np.isfinite(array)):
        raise error(f"{field}: must be finite (found NaN or inf)")
    return array


def as_positions(positions) -> np.ndarray:
    """Via points as an (N, J) array; a 1-D sequence is one joint."""
    array = as_float_array(positions, "positions")
    if array.ndim == 1:
        array = array[:, None]
    if array.ndim != 2 or array.shape[1] == 0:
        raise PlanningError(
            f"positions: must be an (N, J) array of via points, got shape {array.shape}")
    return array


def as_durations(durations, num_segments: int, field: str = "durations") -> np.ndarray:
    """Segment durations as a (num_segments,) array of positive seconds."""
    array = as_float_array(durations, field)
    if array.shape != (num_segments,):
        raise PlanningError(
            f"{field}: need {num_segments} segment durations for {num_segments + 1} "
            f"via points, got shape {array.shape}")
    if np.any(array <= 0):
        raise PlanningError(f"{field}: must be positive, got {array.min():g}")
    return array


def per_joint(value, num_joints: int, field: str, error: type[InputError] = PlanningError,
              finite: bool = True) -> np.ndarray:
    """A scalar broadcast to every joint, or one value per joint, as a (J,) array."""
    array = as_float_array(value, field, error, finite)
    if array.ndim == 0:
        return np.full(num_joints, float(array))
    if array.shape != (num_joints,):
        raise error(
            f"{field}: need one value or {num_joints} (one per joint), got {array.size}")
    return array
