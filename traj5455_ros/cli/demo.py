"""``traj5455 demo``: the paper's two comparisons and its repetitive task, from shipped cases."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from traj5455_ros.cases.case_file import load_case_file
from traj5455_ros.cases.case_planning import PlannedCase, plan_case
from traj5455_ros.core.comparison import compare_methods
from traj5455_ros.core.metrics import STEP_TOLERANCE, knot_jumps
from traj5455_ros.share import config_file
from traj5455_ros.simulation.method_comparison import simulate_methods

from .arguments import DEFAULT_METHOD, DEFAULT_METHODS, node_file_setup, plotted_joint
from .errors import CliError, no_method_planned
from .output import format_table
from .plotting import (PlottingUnavailable, plot_method_comparison, plot_phases,
                       plot_simulation, require_matplotlib)
from .tables import comparison_table, simulation_table

COMPARISON_CASES = ("pick_and_place.yaml", "circle.yaml")
# run on the simulated gantry after each comparison: the paper's vibration claim (5455
# against the cubic spline) and the long-sequence method
SIMULATED_METHODS = ("spl3j", "5455", "5555")
REPETITIVE_CASE = "repetitive.yaml"
DEFAULT_OUT = "traj5455_demo"
# a method could not plan a shipped case, or the repetitive task failed its checks
EXIT_CHECK_FAILED = 1

DESCRIPTION = f"""\
Run the paper's experiments on the cases shipped in config/: the pick & place and the
circular trajectories compared across methods ({' '.join(DEFAULT_METHODS)}) and run
on the simulated gantry ({' '.join(SIMULATED_METHODS)}: residual vibration), and the
repetitive task (speed-up, a repeated cycle, slow-down) planned with the three-phase
procedure and checked for continuous jerk and rest at both ends. Prints the tables and
writes PNG figures to --out (skipped with a note when matplotlib is not installed).

exit status: 0 all planned and checked, 1 a method could not plan a shipped case or a
check failed, 2 bad input (e.g. an --out that cannot be created)."""


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "demo", help="the paper's comparisons and repetitive task on the shipped cases",
        description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", metavar="DIR", default=DEFAULT_OUT,
                        help=f"directory for the figures (default: ./{DEFAULT_OUT})")
    parser.set_defaults(run=run)


def _progress(step: int, total: int, text: str) -> None:
    print(f"[{step}/{total}] {text}", flush=True)


def continuity_checks(planned: PlannedCase) -> list[tuple[str, bool]]:
    """(description, passed) for C3 at every knot and rest at both ends."""
    trajectory = planned.trajectory
    worst_jump, worst_end = 0.0, 0.0
    peaks = trajectory.peaks().as_array()
    for order in range(4):
        values = trajectory.evaluate(trajectory.knots, order)
        # relative to the derivative's own size: positions to their range of travel
        scale = np.ptp(values, axis=0).max() if order == 0 else peaks[order - 1].max()
        scale = max(scale, np.finfo(float).tiny)
        worst_jump = max(worst_jump, np.abs(knot_jumps(trajectory, order)).max(initial=0) / scale)
        if order:
            worst_end = max(worst_end, np.abs(values[[0, -1]]).max() / scale)
    knots = len(trajectory.knots) - 2
    return [(f"position, velocity, acceleration and jerk continuous at all {knots} knots "
             f"(largest step {worst_jump:.1e} of the peak)", worst_jump <= STEP_TOLERANCE),
            (f"starts and ends at rest: velocity, acceleration, jerk 0 (largest "
             f"{worst_end:.1e} of the peak)", worst_end <= STEP_TOLERANCE)]


def phase_table(planned: PlannedCase) -> str:
    rows = [[phase["name"], str(phase["via_points"]), f"{phase['total_time']:.3f}",
             str(phase["repetitions"]), f"{phase['total_time'] * phase['repetitions']:.3f}"]
            for phase in planned.phases]
    rows.append(["total", "", "", "", f"{planned.trajectory.duration:.3f}"])
    return format_table(["phase", "via points", "time [s]", "runs", "total [s]"], rows)


def _output_directory(out: str) -> Path:
    directory = Path(out)
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise CliError(f"--out: cannot create {out}: {error.strerror or error}") from None
    return directory


def run(args: argparse.Namespace) -> int:
    clock = time.perf_counter()
    directory = _output_directory(args.out)
    try:
        require_matplotlib("demo")
        plotting = True
    except PlottingUnavailable as missing:
        print(f"note: figures skipped: {missing}")
        plotting = False
    total = len(COMPARISON_CASES) + 1
    written, status = [], 0
    for step, name in enumerate(COMPARISON_CASES, start=1):
        case = load_case_file(config_file(name))
        _progress(step, total, f"{name}: planning {len(DEFAULT_METHODS)} methods for "
                  "minimum time")
        started = time.perf_counter()
        results = compare_methods(case.positions, case.limits, DEFAULT_METHODS, case.start,
                                  case.end)
        error = no_method_planned(results)
        if error:
            raise error
        print(comparison_table(case, results))
        print(f"      ({time.perf_counter() - started:.2f} s)")
        if any(result.error for result in results):
            status = EXIT_CHECK_FAILED
        setup = node_file_setup(case)
        simulated = simulate_methods(case, SIMULATED_METHODS, setup)
        print(simulation_table(case, simulated, setup))
        if plotting:
            path = directory / f"{case.name}_compare.png"
            plot_method_comparison(str(path), case, results, plotted_joint(case, None),
                                   option="demo")
            written.append(path)
            path = directory / f"{case.name}_simulate.png"
            plot_simulation(str(path), case, simulated, plotted_joint(case, None),
                            option="demo")
            written.append(path)

    task = load_case_file(config_file(REPETITIVE_CASE))
    method = task.method or DEFAULT_METHOD
    _progress(total, total, f"{REPETITIVE_CASE}: speed-up, cycle x {task.repetitions}, "
              f"slow-down with {method} (three-phase procedure)")
    started = time.perf_counter()
    planned = plan_case(task, method, "time")
    print(phase_table(planned))
    print(f"      ({time.perf_counter() - started:.2f} s)")
    for description, passed in continuity_checks(planned):
        print(f"check: {description}: {'ok' if passed else 'FAILED'}")
        if not passed:
            status = EXIT_CHECK_FAILED
    if plotting:
        path = directory / f"{task.name}.png"
        starts, elapsed = [], 0.0
        for phase in planned.phases:
            for run_index in range(phase["repetitions"]):
                label = phase["name"] if phase["repetitions"] == 1 else f"{run_index + 1}"
                starts.append((label, elapsed))
                elapsed += phase["total_time"]
        plot_phases(str(path), planned.trajectory, task.joint_names,
                    task.limits.per_joint(len(task.joint_names)), starts,
                    f"{task.name}: {method}, {planned.trajectory.duration:.2f} s "
                    f"(cycle x {task.repetitions})", task.units, option="demo")
        written.append(path)
    for path in written:
        print(f"wrote {path}")
    print(f"done in {time.perf_counter() - clock:.1f} s")
    return status
