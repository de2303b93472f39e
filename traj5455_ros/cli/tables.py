"""The tables and JSON documents that compare methods on one case: planned (``compare``,
the paper's Tables 2 and 3) and run in closed loop (``simulate``); ``demo`` prints both."""

from __future__ import annotations

import numpy as np

from traj5455_ros.cases.case_file import Case, RepetitiveCase
from traj5455_ros.core.comparison import MethodResult
from traj5455_ros.core.limits import QUANTITIES
from traj5455_ros.simulation.case_simulation import CaseSetup
from traj5455_ros.simulation.closed_loop import SETTLE_TIME
from traj5455_ros.simulation.method_comparison import SimulationResult

from .output import format_table, quantity_unit

# (label, with {acc}, {acc_integral} or {jerk} for the units; value; format)
COMPARISON_ROWS = (
    ("execution time [s]", lambda m: m.duration, "{:.3f}"),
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
    for order, (name, row) in enumerate(zip(QUANTITIES, limits), start=1):
        values = f"{row[0]:g}" if (row == row[0]).all() else "/".join(f"{v:g}" for v in row)
        parts.append(f"{name} {values} {quantity_unit(case.units, order)}")
    return "limits per joint: " + ", ".join(parts)


def comparison_table(case: Case, results: list[MethodResult]) -> str:
    """The paper's table: a row per figure, a column per method, then any failures."""
    header = [f"{case.name} ({len(case.positions)} via points)"] + [r.method for r in results]
    units = _row_units(case.units)
    rows = [[label.format(**units)]
            + [fmt.format(value(r.metrics)) if r.metrics else "n/a" for r in results]
            for label, value, fmt in COMPARISON_ROWS]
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
                "iterations": result.plan.iterations, "status": result.plan.status.value})
    return {"case": case.name, "joint_names": list(case.joint_names), "units": case.units,
            "results": entries}


# (label with a {unit} slot, order of that unit, value of the metrics, format)
SIMULATION_ROWS = (
    ("execution time [s]", None, lambda m: m.duration, "{:.3f}"),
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
            for label, order, value, fmt in SIMULATION_ROWS]
    notes = [f"  {r.method}: n/a: {r.error}" for r in results if r.error]
    return "\n".join([setup_line(setup), format_table(header, rows)] + notes)


def simulation_document(case: Case, results: list[SimulationResult], setup: CaseSetup) -> dict:
    entries = [r.metrics.as_dict() | {"outcome": r.run.outcome.value} if r.metrics
               else {"method": r.method, "outcome": r.run.outcome and r.run.outcome.value,
                     "error": r.error} for r in results]
    return {"case": case.name, "joint_names": list(case.joint_names), "units": case.units,
            "publish_rate": setup.planner.publish_rate, "state_rate": setup.gantry.state_rate,
            "residual_window": SETTLE_TIME, "results": entries}
