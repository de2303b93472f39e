"""A via-point request as plain data, and its validation into the configured joint order.

The plain data mirrors trajectory_msgs/JointTrajectory (``RequestData`` of ``PointData``)
so the node converts messages field by field and everything else stays ROS-free.
Semantics:

* ``joint_names`` must be exactly the configured joints, in any order (reordered here).
* ``points[i].positions`` are the via points.
* The first point's velocities/accelerations (optional) are the start state when the
  robot is idle; the last point's are the end state. A single-point request has no
  start state of its own: its velocities/accelerations are the end state. Interior points
  must leave them empty (the interpolant sets them; silently dropping them would hide
  that the motion does not do what they say).
* ``time_from_start`` all zero: minimum-time planning. Strictly increasing values (the
  first may be 0): the user's timing, relative to the start of the motion; a positive
  first value is the time to reach the first point from the start state.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ..common.joints import joint_indices
from ..core.boundary import BoundaryState
from ..core.errors import PlanningError
from ..core.inputs import as_float_array
from ..core.limits import QUANTITIES


@dataclass(frozen=True)
class PointData:
    """One trajectory_msgs/JointTrajectoryPoint: positions etc. per joint, time in s."""

    positions: Sequence[float]
    velocities: Sequence[float] = ()
    accelerations: Sequence[float] = ()
    time_from_start: float = 0.0


@dataclass(frozen=True)
class RequestData:
    """One trajectory_msgs/JointTrajectory as plain data."""

    joint_names: Sequence[str]
    points: Sequence[PointData] = field(default_factory=tuple)


@dataclass(frozen=True)
class Request:
    """A validated request in the configured joint order.

    ``positions`` (N, J); ``times`` (N,) the user's time_from_start or None for minimum
    time; ``start``/``end`` the boundary states (jerk 0: messages carry none).
    ``start`` is None when the request does not say (then the start state is rest).
    """

    positions: np.ndarray
    times: np.ndarray | None
    start: BoundaryState | None
    end: BoundaryState

    @property
    def num_points(self) -> int:
        return len(self.positions)


def via_point_request(rows: np.ndarray, joint_names: Sequence[str]) -> RequestData:
    """The request of the via_points parameter: (N, J) rows in ``joint_names`` order."""
    return RequestData(tuple(joint_names),
                       tuple(PointData(tuple(float(v) for v in row)) for row in rows))


def _values(values, order: np.ndarray, field: str, optional: bool) -> np.ndarray | None:
    array = as_float_array(values, field)
    if array.size == 0 and optional:
        return None
    if array.shape != (len(order),):
        raise PlanningError(f"{field}: need {len(order)} values (one per joint), "
                            f"got {array.size}")
    return array[order]


def _boundary(point: PointData, order: np.ndarray, index: int) -> BoundaryState | None:
    velocity = _values(point.velocities, order, f"points[{index}].velocities", True)
    acceleration = _values(point.accelerations, order, f"points[{index}].accelerations", True)
    if velocity is None and acceleration is None:
        return None
    zeros = np.zeros(len(order))
    return BoundaryState(zeros if velocity is None else velocity,
                         zeros if acceleration is None else acceleration)


def _rows(points: Sequence[PointData], name: str, order: np.ndarray) -> np.ndarray:
    """(N, J) one field of every point in the configured order, or PlanningError naming the
    first point where it is wrong. One array conversion for thousands of points; the
    point-by-point check runs only to find the point at fault."""
    try:
        rows = np.array([getattr(point, name) for point in points], dtype=float)
        if rows.shape == (len(points), len(order)) and np.all(np.isfinite(rows)):
            return rows[:, order]
    except (TypeError, ValueError):
        pass
    return np.stack([_values(getattr(point, name), order, f"points[{index}].{name}", False)
                     for index, point in enumerate(points)])


def _times(points: Sequence[PointData]) -> np.ndarray | None:
    try:
        times = np.array([point.time_from_start for point in points], dtype=float)
    except (TypeError, ValueError):
        times = None
    if times is None or times.shape != (len(points),) or not np.all(np.isfinite(times)):
        # point by point, to name the one at fault
        times = np.array([as_float_array(point.time_from_start,
                                         f"points[{index}].time_from_start")
                          for index, point in enumerate(points)], dtype=float)
    if not np.any(times):
        return None
    if times[0] < 0:
        raise PlanningError(f"points[0].time_from_start: must be ≥ 0, got {times[0]:g} s")
    backwards = np.flatnonzero(np.diff(times) <= 0)
    if len(backwards):
        index = int(backwards[0]) + 1
        raise PlanningError(
            f"points[{index}].time_from_start: {times[index]:g} s is not after "
            f"points[{index - 1}]'s {times[index - 1]:g} s; give strictly increasing "
            f"times, or all zero for minimum-time planning")
    return times


def check_state_within_limits(state: BoundaryState | None, limits: np.ndarray, field: str,
                              joint_names: Sequence[str]) -> None:
    """PlanningError when an imposed velocity or acceleration exceeds its limit.

    ``limits`` (3, J). ``field`` is the request field the state came from.
    """
    if state is None:
        return
    derivatives = state.derivatives(len(joint_names), field)
    for order, name in enumerate(QUANTITIES[:2]):
        over = np.flatnonzero(np.abs(derivatives[order]) > limits[order])
        if len(over):
            joint = over[0]
            plural = "velocities" if order == 0 else "accelerations"
            raise PlanningError(
                f"{field}.{plural}: joint {joint_names[joint]!r} has {name} "
                f"{derivatives[order, joint]:g}, beyond max_{name} {limits[order, joint]:g}")


def validate_request(data: RequestData, joint_names: Sequence[str],
                     limits: np.ndarray) -> Request:
    """The request in ``joint_names`` order, or PlanningError (JointNamesError for its
    joint_names) naming the field.

    ``limits`` (3, J): start and end states beyond them are rejected here, with the
    request's field names, before any planning.
    """
    if not isinstance(data, RequestData):
        raise PlanningError(f"request: must be a RequestData, got {type(data).__name__}")
    order = joint_indices(data.joint_names, joint_names, "joint_names")
    points = list(data.points)
    if not points:
        raise PlanningError("points: empty; give at least one via point")
    positions = _rows(points, "positions", order)
    last = len(points) - 1
    for index in range(1, last):
        for name in ("velocities", "accelerations"):
            if len(getattr(points[index], name)):
                raise PlanningError(
                    f"points[{index}].{name}: only the first point (start state) and the "
                    f"last (end state) may carry {name}; leave interior ones empty")
    start = _boundary(points[0], order, 0) if last > 0 else None
    end = _boundary(points[last], order, last) or BoundaryState()
    names = list(joint_names)
    check_state_within_limits(start, limits, "points[0]", names)
    check_state_within_limits(end, limits, f"points[{last}]", names)
    return Request(positions=positions, times=_times(points), start=start, end=end)
