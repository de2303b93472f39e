"""A case run in closed loop: both nodes' parameters fitted to the case, and its run on a
simulated gantry at rest at the case's first via point. A repetitive case runs as the
planner's repetitive task (``runtime/cycle.py``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from ..cases.case_file import Case, RepetitiveCase
from ..cases.case_request import case_cycle, case_limit_values, case_request
from ..runtime.parameters import PlannerParameters
from .closed_loop import SETTLE_TIME, ClosedLoopError, ClosedLoopRun, run_closed_loop
from .gantry_parameters import GantryNodeParameters

__all__ = ["CaseSetup", "case_ends", "case_setup", "simulate_case"]


@dataclass(frozen=True)
class CaseSetup:
    """Both nodes' parameters for a case: its joints and limits, the gantry at its start."""

    planner: PlannerParameters
    gantry: GantryNodeParameters


def case_ends(case: Case | RepetitiveCase) -> tuple[np.ndarray, np.ndarray]:
    """(J,) where a case starts and where it ends."""
    if isinstance(case, RepetitiveCase):
        return case.speed_up[0], case.slow_down[-1]
    return case.positions[0], case.positions[-1]


def case_setup(case: Case | RepetitiveCase, planner_values: Mapping[str, object] | None = None,
               gantry_values: Mapping[str, object] | None = None) -> CaseSetup:
    """``planner_values``/``gantry_values`` (node parameters, e.g. from config/planner.yaml
    and config/gantry.yaml) with the case's joints, limits and first via point.

    ParameterError names a parameter that does not fit the case; ClosedLoopError a case
    that does not start at rest (the simulated gantry does).
    """
    if isinstance(case, Case) and any(np.any(np.asarray(value) != 0) for value in
                                      (case.start.velocity, case.start.acceleration,
                                       case.start.jerk)):
        raise ClosedLoopError(f"{case.name}: start: the simulated gantry starts at rest; "
                              "a case with a start velocity or acceleration cannot run")
    planner = PlannerParameters.from_values({**(planner_values or {}),
                                             **case_limit_values(case)})
    gantry = GantryNodeParameters.from_values({
        **(gantry_values or {}), "joint_names": list(case.joint_names),
        "initial_positions": case_ends(case)[0].tolist()})
    return CaseSetup(planner, gantry)


def simulate_case(case: Case | RepetitiveCase, method: str, setup: CaseSetup | None = None,
                  settle_time: float = SETTLE_TIME) -> ClosedLoopRun:
    """``case`` planned with ``method`` and run on a gantry at rest at its first via point
    (``setup``: default parameters of both nodes when None)."""
    setup = setup or case_setup(case)
    request = case_cycle(case, case.joint_names) if isinstance(case, RepetitiveCase) \
        else case_request(case)
    return run_closed_loop(request, setup.planner, setup.gantry.make_model(),
                           setup.gantry.joint_names, settle_time=settle_time, method=method)
