"""``traj5455 simulate``: each method executed by the planner runtime on the simulated
gantry, and the vibration it leaves (the paper's measured Fig. 3 and Tables 2 and 3)."""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass

import numpy as np

from traj5455_ros.cases.case_file import Case, RepetitiveCase, load_case_file
from traj5455_ros.cases.node_parameter_file import NodeParameterFileError, \
    load_node_parameters
from traj5455_ros.common.parameter_schema import ParameterError
from traj5455_ros.runtime.outcome import Outcome
from traj5455_ros.share import config_file
from traj5455_ros.simulation.case_simulation import CaseSetup, case_ends, case_setup, \
    simulate_case
from traj5455_ros.simulation.closed_loop import SETTLE_TIME, ClosedLoopError, ClosedLoopRun
from traj5455_ros.simulation.execution_metrics import ExecutionMetrics, execution_metrics

from .arguments import add_case_argument, add_method_arguments
from .compare import plotted_joint
from .errors import EXIT_INFEASIBLE, CliError
from .output import format_table, quantity_unit, write_json
from .plotting import require_matplotlib, save_figure

PLANNER_NODE, GANTRY_NODE = "traj5455_planner", "traj5455_gantry"
PLANNER_CONFIG, GANTRY_CONFIG = "planner.yaml", "gantry.yaml"

DESCRIPTION = f"""\
Run a via-point case in closed loop, once per method: the planner runtime plans it for
minimum time and streams it at its publish_rate, the simulated gantry (a second-order
servo per axis carrying a lightly damped end-effector mode) follows at its state_rate
and feeds its position back, all in simulated time. Prints per method: execution time,
RMS and peak end-effector acceleration during the motion (Euclidean norm over the axes),
the residual vibration (peak end-effector acceleration in the {SETTLE_TIME:g} s after
arrival), the tracking error (largest |plan - position| of any joint) and the final
position error. The nodes' parameters are read from the same files the demo launch
passes them (the case sets joints, limits and the gantry's start).

exit status: 0 if at least one method completed; 1 if none did (the planner rejected or
aborted each: the reasons are printed); 2 for bad input (one line naming the field)."""


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "simulate", help="run each method on the simulated gantry and compare vibration",
        description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_case_argument(parser, "via points")
    add_method_arguments(parser, "run", "end-effector acceleration")
    parser.add_argument("--json", action="store_true",
                        help="print one JSON object instead of the table: case, joint_names, "
                        "units, publish_rate, state_rate and results, a list with per method "
                        "its figures and outcome, or its error")
    parser.add_argument("--plot", metavar="FILE",
                        help="write a PNG of one axis's end-effector acceleration, one line "
                        "per method, over the motion and after arrival (needs the `plot` "
                        "extra: matplotlib)")
    parser.add_argument("--planner-config", metavar="FILE",
                        help=f"ROS parameter file of the planner (default: the shipped "
                        f"config/{PLANNER_CONFIG})")
    parser.add_argument("--gantry-config", metavar="FILE",
                        help=f"ROS parameter file of the gantry (default: the shipped "
                        f"config/{GANTRY_CONFIG})")
    parser.set_defaults(run=run)


@dataclass(frozen=True)
class SimulationResult:
    """One method's run and figures, or why it has none (the run's outcome and reason)."""

    method: str
    run: ClosedLoopRun
    metrics: ExecutionMetrics | None
    error: str | None = None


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


def node_file_setup(case: Case | RepetitiveCase, planner_file: str | None = None,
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


# (label with a {unit} slot, order of that unit, value of the metrics, format)
ROWS = (
    ("execution time [s]", None, lambda m: m.execution_time, "{:.3f}"),
    ("RMS acc. [{unit}]", 2, lambda m: m.rms_acceleration, "{:.4f}"),
    ("peak acc. [{unit}]", 2, lambda m: m.peak_acceleration, "{:.4f}"),
    (f"residual vib. [{{unit}}] ({SETTLE_TIME:g} s)", 2, lambda m: m.residual_vibration,
     "{:.4f}"),
    ("tracking error [{unit}]", 0, lambda m: m.tracking_error, "{:.2e}"),
    ("final error [{unit}]", 0, lambda m: m.final_error, "{:.1e}"),
)


def setup_line(setup: CaseSetup) -> str:
    """The rates and the plant, in one line above the table."""
    planner, gantry = setup.planner, setup.gantry

    def values(numbers, unit=""):
        unique = sorted(set(numbers))
        return "/".join(f"{v:.3g}" for v in unique) + unit
    bandwidth = [w / (2 * np.pi) for w in gantry.servo_bandwidth]
    flexible = [name for name in gantry.joint_names if name not in gantry.rigid_joints]
    return (f"closed loop: stream {planner.publish_rate:g} Hz, gantry {gantry.state_rate:g} Hz; "
            f"servo {values(bandwidth, ' Hz')} damping {values(gantry.servo_damping)}, "
            f"end-effector mode {values(gantry.mode_frequency, ' Hz')} damping "
            f"{values(gantry.mode_damping)} on {', '.join(flexible) or 'no axis'}")


def _case_words(case: Case | RepetitiveCase) -> str:
    if isinstance(case, RepetitiveCase):
        return (f"speed-up, {case.repetitions} x a cycle of {len(case.cycle)} via points, "
                f"slow-down")
    return f"{len(case.positions)} via points"


def simulation_table(case: Case | RepetitiveCase, results: list[SimulationResult],
                     setup: CaseSetup) -> str:
    """A row per figure, a column per method, then any failures."""
    header = [f"{case.name} ({_case_words(case)})"] + [r.method for r in results]
    rows = [[label.format(unit=quantity_unit(case.units, order)) if order is not None
             else label]
            + [fmt.format(value(r.metrics)) if r.metrics else "n/a" for r in results]
            for label, order, value, fmt in ROWS]
    notes = [f"  {r.method}: n/a: {r.error}" for r in results if r.error]
    return "\n".join([setup_line(setup), format_table(header, rows)] + notes)


def simulation_document(case: Case, results: list[SimulationResult], setup: CaseSetup) -> dict:
    entries = [r.metrics.as_dict() | {"outcome": r.run.outcome.value} if r.metrics
               else {"method": r.method, "outcome": r.run.outcome and r.run.outcome.value,
                     "error": r.error} for r in results]
    return {"case": case.name, "joint_names": list(case.joint_names), "units": case.units,
            "publish_rate": setup.planner.publish_rate, "state_rate": setup.gantry.state_rate,
            "residual_window": SETTLE_TIME, "results": entries}


def plot_simulation(path: str, case: Case, results: list[SimulationResult], joint: int,
                    option: str = "--plot") -> None:
    """End-effector acceleration of one axis per method: whole run, and after arrival."""
    figure = require_matplotlib(option)(2)
    motion, residual = figure.subplots(2, 1)
    name = case.joint_names[joint]
    unit = quantity_unit(case.units, 2)
    for result in results:
        if result.metrics is None:
            continue
        run = result.run
        line, = motion.plot(run.times - run.start_time,
                            run.end_effector_acceleration[:, joint], linewidth=1.0,
                            label=f"{result.method} ({result.metrics.execution_time:.2f} s)")
        motion.axvline(run.end_time - run.start_time, color=line.get_color(), linestyle=":",
                       linewidth=0.9)
        after = run.times >= run.end_time
        residual.plot(run.times[after] - run.end_time,
                      run.end_effector_acceleration[after, joint], color=line.get_color(),
                      linewidth=1.0, label=result.method)
    motion.set_title(f"{case.name}: end-effector acceleration along {name}, closed loop "
                     f"(dotted: arrival)")
    motion.set_xlabel("time from start [s]")
    residual.set_xlabel("time after arrival [s]")
    for axes in (motion, residual):
        axes.set_ylabel(f"{name} acceleration\n[{unit}]")
        axes.grid(alpha=0.3)
    motion.legend(loc="best", fontsize="small", ncols=4)
    save_figure(figure, path, option)


def failure(results: list[SimulationResult]) -> CliError | None:
    """None if some method completed; else one error naming every method's reason (bad
    input never gets this far: the planner refused a well-formed case)."""
    if any(r.metrics for r in results):
        return None
    return CliError("no method completed the case: "
                    + "; ".join(f"{r.method}: {r.error}" for r in results), EXIT_INFEASIBLE)


def run(args: argparse.Namespace) -> int:
    case = load_case_file(args.case)
    if args.axis is not None and not args.plot:
        raise CliError("--axis: chooses the joint drawn by --plot; give --plot FILE too")
    if args.plot:
        require_matplotlib()
        joint = plotted_joint(case, args.axis)
    setup = node_file_setup(case, args.planner_config, args.gantry_config)
    results = simulate_methods(case, args.methods, setup)
    error = failure(results)
    if error:
        raise error
    if args.plot:
        plot_simulation(args.plot, case, results, joint)
    if args.json:
        write_json(simulation_document(case, results, setup), sys.stdout)
    else:
        print(simulation_table(case, results, setup))
    if args.plot:
        print(f"wrote {args.plot}", file=sys.stderr if args.json else sys.stdout)
    return 0
