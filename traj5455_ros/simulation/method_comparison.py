"""One case (via points, or a repetitive task) run in closed loop once per method, and the vibration each leaves:
the paper's measured comparison (Fig. 3, Tables 2 and 3) on the simulated gantry."""

from __future__ import annotations

from dataclasses import dataclass

from ..cases.case_file import Case, RepetitiveCase
from ..runtime.outcome import Outcome
from .case_simulation import CaseSetup, case_ends, simulate_case
from .closed_loop import ClosedLoopRun
from .execution_metrics import ExecutionMetrics, execution_metrics


@dataclass(frozen=True)
class SimulationResult:
    """One method's run and figures, or why it has none (the run's outcome and reason)."""

    method: str
    run: ClosedLoopRun
    metrics: ExecutionMetrics | None
    error: str | None = None


def simulate_methods(case: Case | RepetitiveCase, methods,
                     setup: CaseSetup) -> list[SimulationResult]:
    """Each method's closed-loop run of ``case``, in ``methods`` order."""
    results = []
    for method in dict.fromkeys(methods):
        run = simulate_case(case, method, setup)
        if run.outcome is not Outcome.COMPLETED:
            ended = run.outcome.value if run.outcome else "no outcome"
            results.append(SimulationResult(method, run, None, f"{ended}: {run.reason}"))
            continue
        results.append(SimulationResult(method, run, execution_metrics(run, case_ends(case)[1])))
    return results
