"""How the command line fails: one line on stderr and an exit code, never a traceback."""

from __future__ import annotations

from contextlib import contextmanager

from traj5455_ros.core.comparison import MethodResult
from traj5455_ros.core.errors import InfeasibleError, InputError, Traj5455Error
from traj5455_ros.simulation.method_comparison import SimulationResult

EXIT_INFEASIBLE = 1     # well-formed input for which no timing exists
EXIT_USAGE = 2          # bad input: arguments, case file, or a value the planner refuses


class CliError(Traj5455Error):
    """A failure reported as one line; the message names the field and the problem."""

    def __init__(self, message: str, exit_code: int = EXIT_USAGE):
        super().__init__(message)
        self.exit_code = exit_code


def no_method_planned(results: list[MethodResult]) -> CliError | None:
    """None if some method planned; else one error naming every method's reason."""
    if any(r.plan for r in results):
        return None
    code = EXIT_INFEASIBLE if any(r.infeasible for r in results) else EXIT_USAGE
    return CliError("no method could plan the case: "
                    + "; ".join(f"{r.method}: {r.error}" for r in results), code)


def no_method_completed(results: list[SimulationResult]) -> CliError | None:
    """None if some method completed; else one error naming every method's reason (bad
    input never gets this far: the planner refused a well-formed case)."""
    if any(r.metrics for r in results):
        return None
    return CliError("no method completed the case: "
                    + "; ".join(f"{r.method}: {r.error}" for r in results), EXIT_INFEASIBLE)


@contextmanager
def naming_the_case(source):
    """Errors of planning or running a case name its file first, as errors reading it do."""
    try:
        yield
    except CliError as error:
        raise CliError(f"{source}: {error}", error.exit_code) from None
    except InfeasibleError as error:
        raise CliError(f"{source}: infeasible: {error}", EXIT_INFEASIBLE) from None
    except InputError as error:
        raise CliError(f"{source}: {error}") from None
