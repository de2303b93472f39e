"""Conversion of user input to checked float arrays; errors name the field."""

from __future__ import annotations

import numpy as np

from .errors import PlanningError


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


def as_float_array(value, field: str) -> np.ndarray:
    """``value`` as a float array, or a PlanningError saying why it is not numeric."""
    try:
        given = np.asarray(value)
        # numpy would read '1.5' as a number, and drop an imaginary part with a mere warning
        array = None if given.dtype.kind in "USVc" else given.astype(float)
    except OverflowError:
        # a Python int beyond the largest float
        raise PlanningError(f"{field}: must be finite, got an integer beyond "
                            f"±{np.finfo(float).max:.3g}") from None
    except (TypeError, ValueError):
        array = None
    if array is None:
        raise PlanningError(f"{field}: must be numbers in a rectangular array")
    if not np.all(np.isfinite(array)):
        raise PlanningError(f"{field}: must be finite (found NaN or inf)")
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


def per_joint(value, num_joints: int, field: str) -> np.ndarray:
    """A scalar broadcast to every joint, or one value per joint, as a (J,) array."""
    array = as_float_array(value, field)
    if array.ndim == 0:
        return np.full(num_joints, float(array))
    if array.shape != (num_joints,):
        raise PlanningError(
            f"{field}: need one value or {num_joints} (one per joint), got {array.size}")
    return array


# The planner works in the caller's units: it takes powers of durations up to the sixth
# and squares of positions, which must stay within float64 (about 1e-308 to 1e308).
# Inside these bounds a random sweep of scales plans without a floating-point warning
# (test/core/test_errors.py, benchmarks/fuzz_requests.py); outside them it overflowed
# and reported nonsense, such as an infeasible velocity for a motion of 1e300.
MAX_MAGNITUDE = 1e100
MIN_LIMIT = 1e-100
MAX_TIME_SCALE = 1e40       # seconds: 3e32 years


def check_planning_range(points: np.ndarray, limits: np.ndarray,
                         initial_durations: np.ndarray | None = None) -> None:
    """Refuse a planning problem whose numbers the planner cannot compute with.

    points (N, J); limits (3, J) velocity, acceleration, jerk. The time scale of a joint
    is the least time its largest segment takes at each limit alone, a lower bound of
    any plan's duration.
    """
    for field, values in (("positions", points), ("limits", limits)):
        largest = np.abs(values).max()
        if largest > MAX_MAGNITUDE:
            raise PlanningError(f"{field}: at most {MAX_MAGNITUDE:g} in magnitude can be "
                                f"planned in floating point, got {largest:.3g}")
    smallest = limits.min()
    if smallest < MIN_LIMIT:
        raise PlanningError(f"limits: at least {MIN_LIMIT:g} can be planned in floating "
                            f"point, got {smallest:.3g}")
    travel = np.abs(np.diff(points, axis=0)).max(axis=0, initial=0.0)
    with np.errstate(over="ignore"):            # an overflow is a time scale beyond any bound
        scales = np.stack([travel / limits[0], np.sqrt(travel / limits[1]),
                           np.cbrt(travel / limits[2])])
    order, joint = np.unravel_index(np.argmax(scales), scales.shape)
    if scales[order, joint] > MAX_TIME_SCALE:
        name = ("velocity", "acceleration", "jerk")[order]
        raise PlanningError(
            f"limits.{name}: joint {joint} needs at least {scales[order, joint]:.3g} s to "
            f"travel {travel[joint]:.3g} at {name} limit {limits[order, joint]:.3g}; at most "
            f"{MAX_TIME_SCALE:g} s can be planned in floating point")
    if initial_durations is not None and initial_durations.max() > MAX_TIME_SCALE:
        raise PlanningError(f"initial_durations: at most {MAX_TIME_SCALE:g} s can be "
                            f"planned in floating point, got {initial_durations.max():.3g}")
