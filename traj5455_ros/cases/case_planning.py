"""The minimum-time plan of a case file's problem: a via-point case, or a repetitive task
planned with the paper's three phases."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

from ..core import PlanningError, Progress, Trajectory, plan_min_time, plan_repetitive
from .case_file import Case, RepetitiveCase


@dataclass
class PlannedCase:
    """What every output needs, for a via-point or a repetitive case."""

    trajectory: Trajectory
    method: str
    cost: str
    compute_seconds: float
    iterations: int
    status: str                 # PlanStatus values, comma-joined for a repetitive case
    # name, via_points, total_time, durations, repetitions of each phase of a repetitive case
    phases: list[dict] = field(default_factory=list)


def plan_case(case: Case | RepetitiveCase, method: str, cost: str = "time",
              progress: Callable[[Progress], object] | None = None) -> PlannedCase:
    """``case`` planned with ``method``; a repetitive case for minimum time only.
    ``progress`` is ``plan_min_time``'s (a via-point case's solver iterations)."""
    if isinstance(case, Case):
        plan = plan_min_time(case.positions, case.limits, method, case.start, case.end,
                             cost=cost, progress=progress)
        return PlannedCase(plan.trajectory, plan.method, plan.cost, plan.compute_seconds,
                           plan.iterations, plan.status.value)
    if cost != "time":
        raise PlanningError(f"cost: a repetitive case is planned for minimum time only, "
                            f"got {cost!r}")
    task = plan_repetitive(case.speed_up, case.cycle, case.slow_down, case.repetitions,
                           case.limits, method)
    runs = {"speed_up": 1, "cycle": case.repetitions, "slow_down": 1}
    phases = [dict(name=name, via_points=len(getattr(case, name)),
                   total_time=getattr(task, name).duration,
                   durations=getattr(task, name).durations, repetitions=count)
              for name, count in runs.items()]
    plans = (task.speed_up, task.cycle, task.slow_down)
    statuses = sorted({plan.status.value for plan in plans})
    return PlannedCase(task.trajectory, task.cycle.method, "time", task.compute_seconds,
                       sum(plan.iterations for plan in plans), ",".join(statuses), phases)
