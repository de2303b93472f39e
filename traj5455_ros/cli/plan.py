"""``traj5455 plan``: the minimum-time trajectory of one case, summarized, exported, drawn."""

from __future__ import annotations

import argparse
import sys

from traj5455_ros.cases.case_file import Case, RepetitiveCase, load_case_file
from traj5455_ros.cases.case_planning import PlannedCase, plan_case
from traj5455_ros.core import peak_ratios
from traj5455_ros.core.costs import COSTS
from traj5455_ros.core.methods import METHODS

from .arguments import (DEFAULT_METHOD, add_case_argument, add_json_argument,
                        add_plot_argument, positive_number)
from .errors import CliError, naming_the_case
from .output import QUANTITY_NAMES, format_table, quantity_unit, write_json, write_samples_csv
from .plotting import plot_trajectory, require_figure_file

DEFAULT_RATE = 1000.0

DESCRIPTION = """\
Plan the minimum-time trajectory of a case within its velocity, acceleration and jerk
limits, and print the total time, the segment durations and each joint's peaks against
its limits. A repetitive case (speed_up, cycle, slow_down) is planned with the paper's
three-phase procedure.

exit status: 0 planned, 1 infeasible (no timing satisfies the limits; the reason is
printed), 2 bad input (one line naming the field and the problem)."""


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "plan", help="plan one case and summarize it", description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    add_case_argument(parser, "via points or a repetitive task")
    parser.add_argument("--method", choices=tuple(METHODS),
                        help="interpolation method (default: the case's `method`, else "
                        f"{DEFAULT_METHOD})")
    parser.add_argument("--cost", choices=COSTS, default="time",
                        help="what to minimize: time, time plus ∫jerk² (time_jerk) or "
                        "plus ∫acceleration² (time_energy), weights 1 (default: time; "
                        "repetitive cases: time only)")
    add_json_argument(parser, "the summary", "method, cost, total_time, durations, peaks "
                      "{velocity, acceleration, jerk} (one value per joint), limits, "
                      "compute_seconds, iterations, status, joint_names (and phases, for a "
                      "repetitive case)")
    parser.add_argument("--csv", metavar="FILE",
                        help="write samples: t, then position.J, velocity.J, "
                        "acceleration.J, jerk.J for every joint J")
    parser.add_argument("--rate", metavar="HZ", type=positive_number, default=DEFAULT_RATE,
                        help=f"sample rate of --csv (default: {DEFAULT_RATE:g} Hz)")
    add_plot_argument(parser, "position, velocity, acceleration and jerk with the limits")
    parser.set_defaults(run=run)


class ProgressBar:
    """Solver progress on stderr, shown only once a plan has taken over a second."""

    _AFTER, _EVERY = 1.0, 0.1       # s

    def __init__(self):
        self.shown_at = None

    def __enter__(self):
        return self

    def update(self, progress) -> None:
        if progress.elapsed < self._AFTER or (
                self.shown_at is not None and progress.elapsed - self.shown_at < self._EVERY):
            return
        self.shown_at = progress.elapsed
        sys.stderr.write(f"\rplanning: iteration {progress.iteration}, cost "
                         f"{progress.objective:.6g}, limit excess {max(progress.violation, 0):.1e}, "
                         f"{progress.elapsed:.1f} s ")
        sys.stderr.flush()

    def __exit__(self, *exc) -> None:
        if self.shown_at is not None:
            sys.stderr.write("\n")


def _peak_cells(peak: float, limit: float) -> str:
    return f"{peak:.4g} / {limit:.4g} ({peak / limit:.0%})"


def summary(case: Case | RepetitiveCase, planned: PlannedCase) -> str:
    trajectory = planned.trajectory
    limits = case.limits.per_joint(len(case.joint_names))
    peaks = trajectory.peaks().as_array()
    lines = [f"{case.name}: {len(trajectory.breakpoints)} via points, "
             f"{len(case.joint_names)} joints ({', '.join(case.joint_names)}); "
             f"method {planned.method}, cost {planned.cost}",
             f"total time: {trajectory.duration:.4f} s (planned in "
             f"{planned.compute_seconds * 1e3:.1f} ms, {planned.iterations} iterations, "
             f"{planned.status})"]
    for phase in planned.phases:
        runs = phase["repetitions"]
        repeated = f" x {runs} = {phase['total_time'] * runs:.4f} s" if runs > 1 else ""
        lines.append(f"{phase['name']}: {phase['via_points']} via points, "
                     f"{phase['total_time']:.4f} s{repeated}; durations [s]: "
                     + " ".join(f"{duration:.4f}" for duration in phase["durations"]))
    if not planned.phases:
        lines.append("segment durations [s]: "
                     + " ".join(f"{duration:.4f}" for duration in trajectory.durations))
    header = ["joint"] + [f"{name} [{quantity_unit(case.units, order)}] peak / limit"
                          for order, name in enumerate(QUANTITY_NAMES[1:], start=1)]
    rows = [[name] + [_peak_cells(peaks[order, joint], limits[order, joint])
                      for order in range(3)]
            for joint, name in enumerate(case.joint_names)]
    return "\n".join(lines) + "\n" + format_table(header, rows)


def document(case: Case | RepetitiveCase, planned: PlannedCase) -> dict:
    trajectory = planned.trajectory
    peaks = trajectory.peaks()
    limits = case.limits.per_joint(len(case.joint_names))
    result = {
        "case": case.name,
        "joint_names": list(case.joint_names),
        "method": planned.method,
        "cost": planned.cost,
        "total_time": trajectory.duration,
        "durations": trajectory.durations,
        "peaks": {name: getattr(peaks, name) for name in QUANTITY_NAMES[1:]},
        "limits": {name: limits[order] for order, name in enumerate(QUANTITY_NAMES[1:])},
        "peak_ratio": float(peak_ratios(trajectory, case.limits).max()),
        "compute_seconds": planned.compute_seconds,
        "iterations": planned.iterations,
        "status": planned.status,
    }
    if planned.phases:
        result["phases"] = planned.phases
    return result


def run(args: argparse.Namespace) -> int:
    case = load_case_file(args.case)
    if args.plot:
        require_figure_file(args.plot)      # before planning: a missing extra fails at once
    if isinstance(case, RepetitiveCase) and args.cost != "time":
        raise CliError(f"--cost: a repetitive case is planned for minimum time only, "
                       f"got {args.cost!r}")
    with ProgressBar() as bar, naming_the_case(args.case):
        planned = plan_case(case, args.method or case.method or DEFAULT_METHOD, args.cost,
                            progress=bar.update)
    notes = []
    if args.csv:
        rows = write_samples_csv(args.csv, planned.trajectory, case.joint_names, args.rate)
        notes.append(f"wrote {rows} samples at {args.rate:g} Hz to {args.csv}")
    if args.plot:
        limits = case.limits.per_joint(len(case.joint_names))
        plot_trajectory(args.plot, planned.trajectory, case.joint_names, limits,
                        f"{case.name}: {planned.method}, {planned.trajectory.duration:.3f} s",
                        case.units)
        notes.append(f"wrote {args.plot}")
    if args.json:
        write_json(document(case, planned), sys.stdout)
        for note in notes:              # stdout holds the JSON object alone
            print(note, file=sys.stderr)
    else:
        print(summary(case, planned))
        for note in notes:
            print(note)
    return 0
