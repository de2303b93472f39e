"""Arguments shared by the subcommands: one-line errors, checked value types, and what
the case and node-file arguments name."""

from __future__ import annotations

import argparse
import math
import textwrap

from traj5455_ros.cases import case_file
from traj5455_ros.cases.case_file import Case, RepetitiveCase, load_case_file
from traj5455_ros.core.methods import METHODS
from traj5455_ros.cases.node_parameter_file import NodeParameterFileError, \
    load_node_parameters
from traj5455_ros.common.parameter_schema import ParameterError
from traj5455_ros.share import config_file
from traj5455_ros.simulation.case_simulation import CaseSetup, case_setup
from traj5455_ros.simulation.closed_loop import ClosedLoopError

from .errors import EXIT_USAGE, CliError
from .plotting import require_figure_file

DEFAULT_METHOD = "5455"
PLANNER_NODE, GANTRY_NODE = "traj5455_planner", "traj5455_gantry"
PLANNER_CONFIG, GANTRY_CONFIG = "planner.yaml", "gantry.yaml"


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


def add_comparison_arguments(parser: argparse.ArgumentParser, verb: str, plotted: str,
                             json_fields: str, drawing: str) -> None:
    """What compare and simulate share: the case, --methods (the table's columns), --axis
    (the joint --plot draws), --json and --plot."""
    add_case_argument(parser, "via points")
    parser.add_argument("--methods", nargs="+", choices=tuple(METHODS), metavar="METHOD",
                        default=list(DEFAULT_METHODS),
                        help=f"methods to {verb}, in column order (default: "
                        f"{' '.join(DEFAULT_METHODS)}; choices: {', '.join(METHODS)})")
    parser.add_argument("--axis", metavar="JOINT",
                        help=f"joint whose {plotted} --plot draws, by name or index (default: "
                        "the joint named z, else the last joint)")
    add_json_argument(parser, "the table", json_fields)
    add_plot_argument(parser, drawing)


def add_json_argument(parser: argparse.ArgumentParser, instead_of: str, fields: str) -> None:
    parser.add_argument("--json", action="store_true",
                        help=f"print one JSON object instead of {instead_of}: {fields}")


def add_plot_argument(parser: argparse.ArgumentParser, drawing: str) -> None:
    parser.add_argument("--plot", metavar="FILE",
                        help=f"write a PNG of {drawing} (needs the `plot` extra: matplotlib)")


def joint_to_plot(args: argparse.Namespace, case: Case) -> int | None:
    """The joint --plot draws, or None without --plot; --axis and the figure's format are
    checked before any planning."""
    if args.axis is not None and not args.plot:
        raise CliError("--axis: chooses the joint drawn by --plot; give --plot FILE too")
    if not args.plot:
        return None
    require_figure_file(args.plot)
    return plotted_joint(case, args.axis)


def plotted_joint(case: Case, axis: str | None) -> int:
    """Index of the joint named or numbered by --axis (default: z, else the last)."""
    names = list(case.joint_names)
    if axis is None:
        return names.index("z") if "z" in names else len(names) - 1
    if axis in names:
        return names.index(axis)
    if axis.isdigit() and int(axis) < len(names):
        return int(axis)
    raise CliError(f"--axis: no joint {axis!r}; joints: {', '.join(names)} "
                   f"(or an index 0 to {len(names) - 1})")


def _node_values(path: str | None, default: str, node: str, option: str) -> dict:
    """The node's parameters from ``path`` (or the shipped file; none shipped: defaults)."""
    if path is None:
        shipped = config_file(default)
        if not shipped.is_file():
            return {}
        path = str(shipped)
    try:
        return load_node_parameters(path, node)
    except NodeParameterFileError as error:
        raise CliError(f"{option}: {error}") from None


def node_file_setup(case: Case, planner_file: str | None = None,
                    gantry_file: str | None = None) -> CaseSetup:
    """Both nodes' parameters from their files (default: the shipped ones), fitted to
    ``case``; CliError naming the option or the parameter that does not fit."""
    planner_values = _node_values(planner_file, PLANNER_CONFIG, PLANNER_NODE,
                                  "--planner-config")
    gantry_values = _node_values(gantry_file, GANTRY_CONFIG, GANTRY_NODE, "--gantry-config")
    try:
        return case_setup(case, planner_values, gantry_values)
    except (ParameterError, ClosedLoopError) as error:
        raise CliError(str(error)) from None


def via_point_case(path: str) -> Case:
    """The via-point case in ``path``; a repetitive case is refused with the reason."""
    case = load_case_file(path)
    if isinstance(case, RepetitiveCase):
        raise CliError(f"{path}: cycle: a repetitive case has no single via-point sequence "
                       "to compare methods on; use `traj5455 plan` for it")
    return case
