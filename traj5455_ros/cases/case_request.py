"""A via-point case (``cases.case_file``) as the planner's request and parameters.

The case's via points become a request (``runtime.request.RequestData``); its start and
end states ride on the first and last points' velocities and accelerations, which is all
a trajectory_msgs/JointTrajectory point can carry: a case imposing a nonzero start or end
jerk cannot be sent, and is refused rather than silently sent without it. The case's
limits are planner parameters, not part of a request.
"""

from __future__ import annotations

import numpy as np

from ..core.errors import InputError
from ..runtime.request import PointData, RequestData
from ..common.joints import joint_indices
from ..runtime.cycle import CycleRequest
from .case_file import Case, RepetitiveCase

__all__ = ["CaseRequestError", "case_cycle", "case_limit_values", "case_request",
           "cycle_parameter_values"]


class CaseRequestError(InputError):
    """A case the planner's request cannot express; the message names the field."""


def _row(values: np.ndarray) -> tuple[float, ...]:
    return tuple(float(v) for v in values)


def case_request(case: Case) -> RequestData:
    """The request that plans ``case`` from rest (or from its start state)."""
    for field, state in (("start", case.start), ("end", case.end)):
        jerk = np.asarray(state.jerk, dtype=float)
        if np.any(jerk != 0):
            raise CaseRequestError(f"{case.name}: {field}.jerk: a planner request carries "
                                   f"velocities and accelerations only; it must be 0")
    points = [PointData(_row(row)) for row in case.positions]
    for index, state in ((0, case.start), (len(points) - 1, case.end)):
        velocity, acceleration = (np.asarray(v, dtype=float) for v in
                                  (state.velocity, state.acceleration))
        if np.any(velocity != 0) or np.any(acceleration != 0):
            joints = len(case.joint_names)
            points[index] = PointData(points[index].positions,
                                      _row(np.broadcast_to(velocity, joints)),
                                      _row(np.broadcast_to(acceleration, joints)))
    return RequestData(tuple(case.joint_names), tuple(points))


def case_limit_values(case: Case | RepetitiveCase) -> dict[str, tuple[float, ...]]:
    """The planner parameters that carry the case's joints and limits."""
    limits = case.limits.per_joint(len(case.joint_names))
    return {"joint_names": tuple(case.joint_names),
            "max_velocity": _row(limits[0]), "max_acceleration": _row(limits[1]),
            "max_jerk": _row(limits[2])}


def case_cycle(case: RepetitiveCase, joint_names) -> CycleRequest:
    """The planner's repetitive task of ``case``, its rows in ``joint_names`` order;
    JointNamesError if the case's joints are not those."""
    order = joint_indices(case.joint_names, joint_names, "joint_names")
    return CycleRequest(case.speed_up[:, order], case.cycle[:, order],
                        case.slow_down[:, order], case.repetitions)


def cycle_parameter_values(case: RepetitiveCase, joint_names) -> dict[str, object]:
    """The planner's cycle_* parameters (rows in ``joint_names`` order, row-major) that
    make ``~/run_cycle`` run ``case``; JointNamesError if its joints are not those."""
    task = case_cycle(case, joint_names)
    return {"cycle_speed_up": task.speed_up.ravel().tolist(),
            "cycle_points": task.cycle.ravel().tolist(),
            "cycle_slow_down": task.slow_down.ravel().tolist(),
            "cycle_repetitions": int(task.repetitions)}
