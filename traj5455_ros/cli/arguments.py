"""Argument parsing shared by the subcommands: one-line errors and checked value types."""

from __future__ import annotations

import argparse
import math
import textwrap

from traj5455_ros.cases import case_file
from traj5455_ros.cases.case_file import Case, RepetitiveCase, load_case_file
from traj5455_ros.core.methods import METHODS

from .errors import EXIT_USAGE, CliError


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line (argparse prints the usage too)."""

    def error(self, message: str):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def positive_number(text: str) -> float:
    """argparse type: a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return value


def add_case_argument(parser: argparse.ArgumentParser, kinds: str) -> None:
    """The CASE.yaml positional, with the case file format as the help's epilog."""
    parser.add_argument("case", metavar="CASE.yaml",
                        help=f"case file ({kinds}; YAML or JSON, format below)")
    # the loader's own documentation, so that the help cannot drift from the code
    # (absent under python -OO, which strips docstrings)
    if case_file.__doc__:
        body = textwrap.dedent(case_file.__doc__.split("\n", 1)[1]).strip()
        parser.epilog = "case file format:\n" + textwrap.indent(body, "  ")


# the paper's order, then the two jerk-continuous methods it does not have
DEFAULT_METHODS = ("spl3j", "434", "445", "5455", "bspl5j", "545", "5555")


def add_method_arguments(parser: argparse.ArgumentParser, verb: str, plotted: str) -> None:
    """--methods (the columns) and --axis (the joint --plot draws) of compare and simulate."""
    parser.add_argument("--methods", nargs="+", choices=tuple(METHODS), metavar="METHOD",
                        default=list(DEFAULT_METHODS),
                        help=f"methods to {verb}, in column order (default: "
                        f"{' '.join(DEFAULT_METHODS)}; choices: {', '.join(METHODS)})")
    parser.add_argument("--axis", metavar="JOINT",
                        help=f"joint whose {plotted} --plot draws, by name or index (default: "
                        "the joint named z, else the last joint)")


def via_point_case(path: str) -> Case:
    """The via-point case in ``path``; a repetitive case is refused with the reason."""
    case = load_case_file(path)
    if isinstance(case, RepetitiveCase):
        raise CliError(f"{path}: cycle: a repetitive case has no single via-point sequence "
                       "to compare methods on; use `traj5455 plan` for it")
    return case
