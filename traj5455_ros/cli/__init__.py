"""The ``traj5455`` command: plan, compare and demonstrate trajectories from case files.

Every subcommand is a module of this package with ``add_parser(subparsers)`` (which sets
``run`` as the parser's default) and ``run(args) -> int``; registering one is adding its
name to SUBCOMMANDS. Failures are one line on stderr with exit status 2 (bad input) or
1 (infeasible), never a traceback.
"""

from __future__ import annotations

import importlib
import os
import sys

from traj5455_ros import __version__
from traj5455_ros.core import InfeasibleError, InputError

from .arguments import OneLineParser
from .errors import EXIT_INFEASIBLE, EXIT_USAGE, CliError

SUBCOMMANDS = ("plan", "compare", "demo", "simulate")

# Set to see the traceback of an unexpected error (a bug) instead of its one-line report.
TRACEBACK_VARIABLE = "TRAJ5455_TRACEBACK"
EXIT_INTERNAL = 70      # EX_SOFTWARE of sysexits.h


def build_parser() -> OneLineParser:
    parser = OneLineParser(
        prog="traj5455",
        description="Minimum-time, jerk-continuous trajectories through via points "
        "(the 5455 method of Boscariol, Gasparetto & Zanotto 2012) and the methods it is "
        "compared with. Run `traj5455 COMMAND --help` for each command.")
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in SUBCOMMANDS:
        importlib.import_module(f"{__name__}.{name}").add_parser(subparsers)
    return parser


def _prefer_replacement_over_crash(stream) -> None:
    # Tables use ∫, ² and ³: on a terminal that cannot show them, print '?' instead of
    # dying with UnicodeEncodeError.
    encoding = getattr(stream, "encoding", None) or "ascii"
    try:
        "∫²³".encode(encoding)
    except (UnicodeEncodeError, LookupError):
        if hasattr(stream, "reconfigure"):
            stream.reconfigure(errors="replace")


def main(argv: list[str] | None = None) -> int:
    """Run the command line ``argv`` (default: sys.argv[1:]); returns the exit status."""
    for stream in (sys.stdout, sys.stderr):
        _prefer_replacement_over_crash(stream)
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exit_request:          # --help, --version, or a usage error
        return exit_request.code if isinstance(exit_request.code, int) else EXIT_USAGE
    prog = f"traj5455 {args.command}"
    try:
        return args.run(args)
    except CliError as error:
        return _fail(prog, str(error), error.exit_code)
    except InfeasibleError as error:
        return _fail(prog, f"infeasible: {error}", EXIT_INFEASIBLE)
    except InputError as error:
        return _fail(prog, str(error), EXIT_USAGE)
    except KeyboardInterrupt:
        return _fail(prog, "interrupted", 130)
    except BrokenPipeError:
        # the reader (e.g. `| head`) left: nothing more to say, and nowhere to say it;
        # point stdout at devnull so the interpreter's final flush does not complain
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 128 + 13     # what a shell reports for a process ended by SIGPIPE
    except Exception as error:      # a bug: still one line, unless asked for the traceback
        if os.environ.get(TRACEBACK_VARIABLE):
            raise
        return _fail(prog, f"internal error: {type(error).__name__}: {error} (please report "
                     f"it; set {TRACEBACK_VARIABLE}=1 to see the traceback)", EXIT_INTERNAL)


def _fail(prog: str, message: str, code: int) -> int:
    print(f"{prog}: error: {' '.join(message.split())}", file=sys.stderr)
    return code
