"""``interpolate``: the trajectory of a method through via points with given timing."""

from __future__ import annotations

import numpy as np

from .assembly import System
from .boundary import BoundaryState
from .errors import PlanningError
from .inputs import as_durations, as_positions
from .limits import QUANTITIES
from .methods import JERK_AT_BOTH_ENDS, Method, get_method
from .trajectory import Trajectory

MIN_POINTS = 2


def boundary_derivatives(method: Method, num_joints: int, start: BoundaryState,
                         end: BoundaryState) -> tuple[np.ndarray, np.ndarray]:
    """(3, J) start and end derivatives, refusing what the method cannot impose."""
    states = []
    for field, state, orders in (("start", start, method.start_orders),
                                 ("end", end, method.end_orders)):
        if not isinstance(state, BoundaryState):
            raise PlanningError(f"{field}: must be a BoundaryState, got {type(state).__name__}")
        derivatives = state.derivatives(num_joints, field)
        for order in range(orders, 3):
            if np.any(derivatives[order] != 0):
                raise PlanningError(
                    f"{field}.{QUANTITIES[order]}: method {method.name!r} cannot impose it "
                    f"(it must be 0); {', '.join(JERK_AT_BOTH_ENDS)} impose the jerk at both ends")
        states.append(derivatives)
    return states[0], states[1]


def check_points(positions) -> np.ndarray:
    """(N, J) via points, at least MIN_POINTS of them."""
    points = as_positions(positions)
    if len(points) < MIN_POINTS:
        raise PlanningError(f"positions: need at least {MIN_POINTS} via points, "
                            f"got {len(points)}")
    return points


def interpolate(positions, durations, method: str = "5455",
                start: BoundaryState = BoundaryState(),
                end: BoundaryState = BoundaryState()) -> Trajectory:
    """The unique trajectory of ``method`` through ``positions`` with segment ``durations``.

    positions: (N, J) or (N,) via points; durations: (N-1,) seconds per segment.
    Sequences shorter than a method's own pattern (5455 and 5555 on 2 or 3 via points)
    use quintic pieces split at each segment's mid-time (see ``methods._split_layout``).
    """
    spec = get_method(method)
    points = check_points(positions)
    timing = as_durations(durations, len(points) - 1)
    start_state, end_state = boundary_derivatives(spec, points.shape[1], start, end)
    layout = spec.layout(len(timing))
    system = System(layout, timing)
    with np.errstate(over="ignore", invalid="ignore"):
        coefficients = system.solve(points, start_state, end_state)
    if not np.all(np.isfinite(coefficients)):
        raise PlanningError(_overflow_reason(system, points, start_state, end_state))
    return Trajectory(spec.name, layout, timing, coefficients,
                      np.vstack([points[-1], end_state[:layout.end_orders]]))


def _overflow_reason(system: System, points: np.ndarray, start: np.ndarray,
                     end: np.ndarray) -> str:
    """Why a solve overflowed: the size of an input, or else the durations.

    The coefficients are linear in the inputs, so a solve scaled to unit inputs that
    stays finite puts the blame on their size; the largest one is named.
    """
    inputs = {"positions": points}
    for field, state in (("start", start), ("end", end)):
        for order, name in enumerate(("velocity", "acceleration", "jerk")):
            inputs[f"{field}.{name}"] = state[order]
    sizes = {field: float(np.abs(value).max()) for field, value in inputs.items()}
    largest = max(sizes, key=sizes.get)
    with np.errstate(over="ignore", invalid="ignore"):
        unit = system.solve(points / sizes[largest], start / sizes[largest],
                            end / sizes[largest])
    if np.all(np.isfinite(unit)):
        return (f"{largest}: {sizes[largest]:.3g} is too large: the trajectory through it "
                f"overflows floating point")
    return "durations: too far apart to solve in floating point"
