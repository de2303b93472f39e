"""One via-point problem planned for minimum time with each method, and each plan's
metrics: the comparison of the paper's Tables 2 and 3."""

from __future__ import annotations

from dataclasses import dataclass

from .boundary import BoundaryState
from .errors import InfeasibleError, PlanningError
from .limits import Limits
from .metrics import TrajectoryMetrics, trajectory_metrics
from .timing import Plan, plan_min_time


@dataclass(frozen=True)
class MethodResult:
    """One method's plan and figures, or why it has none."""

    method: str
    plan: Plan | None
    metrics: TrajectoryMetrics | None
    error: str | None = None
    infeasible: bool = False


def compare_methods(positions, limits: Limits, methods, start: BoundaryState = BoundaryState(),
                    end: BoundaryState = BoundaryState()) -> list[MethodResult]:
    """Each method's minimum-time plan through ``positions`` and its metrics, in
    ``methods`` order (repeats once); a method that cannot plan it has its reason."""
    results = []
    for method in dict.fromkeys(methods):
        try:
            plan = plan_min_time(positions, limits, method, start, end)
        except PlanningError as error:
            results.append(MethodResult(method, None, None, str(error),
                                        isinstance(error, InfeasibleError)))
            continue
        results.append(MethodResult(method, plan, trajectory_metrics(plan.trajectory)))
    return results
