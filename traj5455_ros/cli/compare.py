"""``traj5455 compare``: one case planned with every method, tabulated like the paper's
Tables 2 and 3 and drawn like its Figs. 2 and 4."""

from __future__ import annotations

import argparse

from traj5455_ros.core.comparison import compare_methods

from .arguments import add_comparison_arguments, joint_to_plot, via_point_case
from .errors import naming_the_case, no_method_planned
from .output import print_report
from .plotting import plot_method_comparison
from .tables import comparison_document, comparison_table

DESCRIPTION = """\
Plan a via-point case for minimum time with each method and print the paper's comparison
table (one column per method): execution time, RMS of the end-effector acceleration
(Euclidean norm over the joints, exact), its time integral ∫‖acc‖² dt, peak |jerk| of any
joint, the number of jerk discontinuities (a nonzero jerk at the start or the end counts:
the robot is at rest before and after) and the largest |jerk| at either end.

A method that cannot plan the case (e.g. one that cannot impose a nonzero end jerk) is
shown as n/a with the reason. exit status: 0 if at least one method planned; otherwise
one line with each method's reason and 1 if a method was infeasible, else 2 (bad input)."""


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "compare", help="plan one case with every method and tabulate",
        description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_comparison_arguments(
        parser, "compare", "acceleration and jerk",
        json_fields="case, joint_names, units and results, a list with per method its "
        "metrics, durations and compute_seconds, or its error",
        drawing="one joint's acceleration and jerk against time, one line per method")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    case = via_point_case(args.case)
    joint = joint_to_plot(args, case)
    with naming_the_case(args.case):
        results = compare_methods(case.positions, case.limits, args.methods, case.start,
                                  case.end)
        error = no_method_planned(results)
        if error:
            raise error
    if args.plot:
        plot_method_comparison(args.plot, case, results, joint)
    print_report(args, comparison_table(case, results), comparison_document(case, results))
    return 0
