"""``traj5455 compare``: one case planned with every method, tabulated like the paper's
Tables 2 and 3 and drawn like its Figs. 2 and 4."""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass

from traj5455_ros.cases.case_file import Case
from traj5455_ros.core import (InfeasibleError, Plan, PlanningError, TrajectoryMetrics,
                               plan_min_time, trajectory_metrics)

from .arguments import add_case_argument, add_method_arguments, via_point_case
from .errors import EXIT_INFEASIBLE, EXIT_USAGE, CliError
from .output import format_table, quantity_unit, write_json
from .plotting import plot_comparison, require_matplotlib

# the paper's column order, then the two variants this package adds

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
    add_case_argument(parser, "via points")
    add_method_arguments(parser, "compare", "acceleration and jerk")
    parser.add_argument("--json", action="store_true",
                        help="print one JSON object instead of the table: case, "
                        "joint_names, units and results, a list with per method its "
                        "metrics, durations and compute_seconds, or its error")
    parser.add_argument("--plot", metavar="FILE",
                        help="write a PNG of one joint's acceleration and jerk against time, "
                        "one line per method (needs the `plot` extra: matplotlib)")
    parser.set_defaults(run=run)


@dataclass(frozen=True)
class MethodResult:
    """One method's plan and figures, or why it has none."""

    method: str
    plan: Plan | None
    metrics: TrajectoryMetrics | None
    error: str | None = None
    infeasible: bool = False


def compare_case(case: Case, methods) -> list[MethodResult]:
    """Each method's minimum-time plan of ``case`` and its metrics, in ``methods`` order."""
    results = []
    for method in dict.fromkeys(methods):
        try:
            plan = plan_min_time(case.positions, case.limits, method, case.start, case.end)
        except PlanningError as error:
            results.append(MethodResult(method, None, None, str(error),
                                        isinstance(error, InfeasibleError)))
            continue
        results.append(MethodResult(method, plan, trajectory_metrics(plan.trajectory)))
    return results


# (label, with {acc}, {acc_integral} or {jerk} for the units; value; format)
ROWS = (
    ("execution time [s]", lambda m: m.execution_time, "{:.3f}"),
    ("RMS acc. [{acc}]", lambda m: m.rms_acceleration, "{:.4f}"),
    ("∫acc² [{acc_integral}]", lambda m: m.acceleration_integral, "{:.4f}"),
    ("peak jerk [{jerk}]", lambda m: m.peak_jerk, "{:.3f}"),
    ("jerk discontinuities", lambda m: m.jerk_discontinuities, "{:d}"),
    ("end jerk [{jerk}]", lambda m: m.end_jerk, "{:.3f}"),
)


def _row_units(units: str | None) -> dict:
    return {"acc": quantity_unit(units, 2), "jerk": quantity_unit(units, 3),
            "acc_integral": f"{quantity_unit(units, 0)}²/s³"}     # ∫ (units/s²)² dt


def _limits_line(case: Case) -> str:
    limits = case.limits.per_joint(len(case.joint_names))
    parts = []
    for order, (name, row) in enumerate(zip(("velocity", "acceleration", "jerk"), limits),
                                        start=1):
        values = f"{row[0]:g}" if (row == row[0]).all() else "/".join(f"{v:g}" for v in row)
        parts.append(f"{name} {values} {quantity_unit(case.units, order)}")
    return "limits per joint: " + ", ".join(parts)


def comparison_table(case: Case, results: list[MethodResult]) -> str:
    """The paper's table: a row per figure, a column per method, then any failures."""
    header = [f"{case.name} ({len(case.positions)} via points)"] + [r.method for r in results]
    units = _row_units(case.units)
    rows = [[label.format(**units)]
            + [fmt.format(value(r.metrics)) if r.metrics else "n/a" for r in results]
            for label, value, fmt in ROWS]
    notes = [f"  {r.method}: n/a: {r.error}" for r in results if r.error]
    return "\n".join([_limits_line(case), format_table(header, rows)] + notes)


def comparison_document(case: Case, results: list[MethodResult]) -> dict:
    entries = []
    for result in results:
        if result.error:
            entries.append({"method": result.method, "error": result.error,
                            "infeasible": result.infeasible})
        else:
            entries.append(result.metrics.as_dict() | {
                "durations": result.plan.durations,
                "compute_seconds": result.plan.compute_seconds,
                "iterations": result.plan.iterations, "status": result.plan.status})
    return {"case": case.name, "joint_names": list(case.joint_names), "units": case.units,
            "results": entries}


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


def plot_results(path: str, case: Case, results: list[MethodResult], joint: int,
                 option: str = "--plot") -> None:
    planned = [r.plan.trajectory for r in results if r.plan]
    plot_comparison(path, planned, joint, case.joint_names[joint],
                    f"{case.name}: {case.joint_names[joint]} axis, minimum-time plans",
                    case.units, option)


def failure(results: list[MethodResult]) -> CliError | None:
    """None if some method planned; else one error naming every method's reason."""
    if any(r.plan for r in results):
        return None
    code = EXIT_INFEASIBLE if any(r.infeasible for r in results) else EXIT_USAGE
    return CliError("no method could plan the case: "
                    + "; ".join(f"{r.method}: {r.error}" for r in results), code)


def run(args: argparse.Namespace) -> int:
    case = via_point_case(args.case)
    if args.axis is not None and not args.plot:
        raise CliError("--axis: chooses the joint drawn by --plot; give --plot FILE too")
    if args.plot:
        require_matplotlib()
        joint = plotted_joint(case, args.axis)
    results = compare_case(case, args.methods)
    error = failure(results)
    if error:
        raise error
    if args.plot:
        plot_results(args.plot, case, results, joint)
    if args.json:
        write_json(comparison_document(case, results), sys.stdout)
    else:
        print(comparison_table(case, results))
    if args.plot:
        print(f"wrote {args.plot}", file=sys.stderr if args.json else sys.stdout)
    return 0
