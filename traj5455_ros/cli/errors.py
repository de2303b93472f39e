"""How the command line fails: one line on stderr and an exit code, never a traceback."""

from traj5455_ros.core.errors import Traj5455Error

EXIT_INFEASIBLE = 1     # well-formed input for which no timing exists
EXIT_USAGE = 2          # bad input: arguments, case file, or a value the planner refuses


class CliError(Traj5455Error):
    """A failure reported as one line; the message names the field and the problem."""

    def __init__(self, message: str, exit_code: int = EXIT_USAGE):
        super().__init__(message)
        self.exit_code = exit_code
