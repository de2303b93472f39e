"""Conversion of user input to checked float arrays; errors name the field.

``as_float_array`` and ``per_joint`` raise a PlanningError by default; a caller outside
planning passes its own ``error`` class (the gantry model its GantryParameterError), and
``finite=False`` where an infinity means something (an open position limit).
"""

from __future__ import annotations

import numpy as np

from .errors import InputError, PlanningError

# Interpolation and planning work in the caller's units: they take powers of durations up
# to the sixth and squares of positions, which must stay within float64 (about 1e-308 to
# 1e308). Within these bounds a random sweep of scales plans without a floating-point
# warning (test/core/test_errors.py; thousands in benchmarks/fuzz_requests.py); beyond
# them positions of 1e300 overflowed and were reported as an infeasible velocity.
MAX_MAGNITUDE = 1e100       # positions, boundary states, limits
MIN_LIMIT = 1e-100
MIN_DURATION, MAX_DURATION = 1e-30, 1e40     # seconds; 1e40 s is 3e32 years


def brief(value, width: int = 40) -> str:
    """``repr(value)`` on one line and at most ``width`` characters, for error messages."""
    try:
        text = " ".join(repr(value).split())
    except ValueError:          # an int of more than 4300 digits has no decimal string
        return f"an integer of {value.bit_length()} bits"
    if len(text) <= width:
        return text
    return f"an integer of {len(text)} digits" if isinstance(value, int) \
        else text[:width - 1] + "…"


def as_float_array(value, field: str, error: type[InputError] = PlanningError,
                   finite: bool = True) -> np.ndarray:
    """``value`` as a float array, or ``error`` saying why it is not numeric (or finite)."""
    try:
        given = np.asarray(value)
        # numpy would read '1.5' as a number, and drop an imaginary part with a mere warning
        array = None if given.dtype.kind in "USVc" else given.astype(float)
    except OverflowError:
        # a Python int beyond the largest float
        raise error(f"{field}: must be finite, got an integer beyond "
                    f"±{np.finfo(float).max:.3g}") from None
    except (TypeError, ValueError):
        array = None
    if array is None:
        raise error(f"{field}: must be numbers in a rectangular array")
    if finite and not np.all(np.isfinite(array)):
        raise error(f"{field}: must be finite (found NaN or inf)")
    return array


def _within_magnitude(array: np.ndarray, field: str,
                      error: type[InputError] = PlanningError) -> np.ndarray:
    largest = np.abs(array).max(initial=0.0)
    if largest > MAX_MAGNITUDE:
        raise error(f"{field}: must be at most {MAX_MAGNITUDE:g} in magnitude (the range "
                    f"planning computes in floating point), got {largest:.3g}")
    return array


def as_positions(positions) -> np.ndarray:
    """Via points as an (N, J) array; a 1-D sequence is one joint."""
    array = _within_magnitude(as_float_array(positions, "positions"), "positions")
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
    if array.min() < MIN_DURATION or array.max() > MAX_DURATION:
        raise PlanningError(f"{field}: must be from {MIN_DURATION:g} to {MAX_DURATION:g} s "
                            f"(the range planning computes in floating point), got "
                            f"{array.min():.3g} to {array.max():.3g}")
    return array


def per_joint(value, num_joints: int, field: str, error: type[InputError] = PlanningError,
              finite: bool = True) -> np.ndarray:
    """A scalar broadcast to every joint, or one value per joint, as a (J,) array; a finite
    quantity (a limit, a boundary state) also within MAX_MAGNITUDE."""
    array = as_float_array(value, field, error, finite)
    if finite:
        _within_magnitude(array, field, error)
    if array.ndim == 0:
        return np.full(num_joints, float(array))
    if array.shape != (num_joints,):
        raise error(
            f"{field}: need one value or {num_joints} (one per joint), got {array.size}")
    return array


def check_planning_range(points: np.ndarray, limits: np.ndarray) -> None:
    """Refuse limits whose plan through ``points`` (N, J) the planner cannot compute.

    limits (3, J): velocity, acceleration, jerk. A joint's time scale is the least time
    its largest segment takes at each limit alone, a lower bound of any plan's duration.
    """
    smallest = limits.min()
    if smallest < MIN_LIMIT:
        raise PlanningError(f"limits: must be at least {MIN_LIMIT:g} (the range planning "
                            f"computes in floating point), got {smallest:.3g}")
    travel = np.abs(np.diff(points, axis=0)).max(axis=0, initial=0.0)
    scales = np.stack([travel / limits[0], np.sqrt(travel / limits[1]),
                       np.cbrt(travel / limits[2])])
    order, joint = np.unravel_index(np.argmax(scales), scales.shape)
    if scales[order, joint] > MAX_DURATION:
        name = ("velocity", "acceleration", "jerk")[order]
        raise PlanningError(
            f"limits.{name}: joint {joint} needs at least {scales[order, joint]:.3g} s to "
            f"travel {travel[joint]:.3g} at {name} limit {limits[order, joint]:.3g}; at most "
            f"{MAX_DURATION:g} s can be planned in floating point")
