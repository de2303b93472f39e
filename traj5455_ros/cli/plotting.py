"""PNG figures with matplotlib's Agg canvas (no display, no pyplot state).

matplotlib is the optional extra ``plot``; without it ``require_matplotlib`` raises
PlottingUnavailable, which the commands report as one line (the demo skips its figures).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from traj5455_ros.cases.case_file import Case
from traj5455_ros.core import Trajectory
from traj5455_ros.core.comparison import MethodResult
from traj5455_ros.simulation.method_comparison import SimulationResult

from .errors import CliError
from .output import QUANTITY_NAMES, quantity_unit

INSTALL_HINT = "pip install traj5455_ros[plot]"
SAMPLES = 1500
_WIDTH, _PANEL_HEIGHT = 9.0, 2.2


class PlottingUnavailable(CliError):
    """matplotlib is not installed."""


def require_matplotlib(option: str = "--plot"):
    """The matplotlib Figure class, or PlottingUnavailable naming the option and the fix."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        raise PlottingUnavailable(f"{option}: needs matplotlib, which is not installed; "
                                  f"install it with: {INSTALL_HINT}") from None

    def new_figure(panels: int) -> Figure:
        figure = Figure(figsize=(_WIDTH, _PANEL_HEIGHT * panels + 0.6), layout="constrained")
        FigureCanvasAgg(figure)
        return figure
    return new_figure


def require_figure_file(path: str, option: str = "--plot") -> None:
    """Check, before any planning, that matplotlib is there and writes ``path``'s format."""
    require_matplotlib(option)
    from matplotlib.backend_bases import FigureCanvasBase
    formats = FigureCanvasBase.get_supported_filetypes()
    suffix = Path(path).suffix[1:].lower()
    if suffix and suffix not in formats:
        raise CliError(f"{option}: cannot write {path}: .{suffix} is not an image format "
                       f"matplotlib writes; use one of {', '.join(sorted(formats))}")


def save_figure(figure, path: str, option: str) -> None:
    try:
        figure.savefig(Path(path), dpi=110)
    except OSError as error:
        raise CliError(f"{option}: cannot write {path}: {error.strerror or error}") from None
    except (RuntimeError, ValueError) as error:     # e.g. .pgf without a LaTeX installed
        raise CliError(f"{option}: cannot write {path}: {error}") from None


def _times(trajectory: Trajectory) -> np.ndarray:
    # the knots twice: the PPoly gives the right limit there, so jerk steps draw vertical
    knots = trajectory.knots
    return np.sort(np.concatenate([np.linspace(0, trajectory.duration, SAMPLES),
                                   knots, np.nextafter(knots[1:], -np.inf)]))


def _mark_via_points(axes, trajectory: Trajectory) -> None:
    for time in trajectory.breakpoints[1:-1]:
        axes.axvline(time, color="0.85", linewidth=0.8, zorder=0)


def _joint_panel(axes, trajectory: Trajectory, times: np.ndarray, order: int, joint_names,
                 limits: np.ndarray, units: str | None) -> None:
    """One derivative of every joint, with its ±limit dashed in the joint's colour."""
    values = trajectory.evaluate(times, order)
    for joint, name in enumerate(joint_names):
        line, = axes.plot(times, values[:, joint], linewidth=1.1, label=name)
        if order:
            for sign in (1, -1):
                axes.axhline(sign * limits[order - 1, joint], color=line.get_color(),
                             linestyle="--", linewidth=0.8, alpha=0.7)
    axes.set_ylabel(f"{QUANTITY_NAMES[order]}\n[{quantity_unit(units, order)}]")
    axes.grid(alpha=0.3)


def plot_trajectory(path: str, trajectory: Trajectory, joint_names, limits: np.ndarray,
                    title: str, units: str | None, option: str = "--plot") -> None:
    """Position, velocity, acceleration and jerk of every joint; ``limits`` (3, J) dashed."""
    figure = require_matplotlib(option)(4)
    panels = figure.subplots(4, 1, sharex=True)
    times = _times(trajectory)
    for order, axes in enumerate(panels):
        _joint_panel(axes, trajectory, times, order, joint_names, limits, units)
        _mark_via_points(axes, trajectory)
    panels[0].legend(loc="best", fontsize="small", ncols=len(joint_names))
    panels[0].set_title(title)
    panels[-1].set_xlabel("time [s]")
    save_figure(figure, path, option)


def plot_phases(path: str, trajectory: Trajectory, joint_names, limits: np.ndarray,
                phase_starts: list[tuple[str, float]], title: str, units: str | None,
                option: str = "--plot") -> None:
    """Position, acceleration and jerk of a multi-phase task, phases shaded and named.

    ``phase_starts``: (name, start time) of each phase, in order.
    """
    figure = require_matplotlib(option)(3)
    panels = figure.subplots(3, 1, sharex=True)
    times = _times(trajectory)
    ends = [start for _, start in phase_starts[1:]] + [trajectory.duration]
    for axes, order in zip(panels, (0, 2, 3)):
        _joint_panel(axes, trajectory, times, order, joint_names, limits, units)
        for index, ((_, start), end) in enumerate(zip(phase_starts, ends)):
            if index % 2:
                axes.axvspan(start, end, color="0.93", zorder=0)
    for (name, start), end in zip(phase_starts, ends):
        panels[0].annotate(name, xy=(0.5 * (start + end), 1.0), xycoords=("data", "axes fraction"),
                           ha="center", va="bottom", fontsize="x-small")
    panels[0].legend(loc="best", fontsize="small", ncols=len(joint_names))
    figure.suptitle(title)
    panels[-1].set_xlabel("time [s]")
    save_figure(figure, path, option)


def plot_method_comparison(path: str, case: Case, results: list[MethodResult], joint: int,
                           option: str = "--plot") -> None:
    """Acceleration and jerk of one joint, one line per planned method (the paper's Figs.
    2 and 4)."""
    figure = require_matplotlib(option)(2)
    panels = figure.subplots(2, 1, sharex=True)
    for trajectory in [r.plan.trajectory for r in results if r.plan]:
        times = _times(trajectory)
        for axes, order in zip(panels, (2, 3)):
            axes.plot(times, trajectory.evaluate(times, order)[:, joint], linewidth=1.2,
                      label=trajectory.method)
    joint_name = case.joint_names[joint]
    for axes, order in zip(panels, (2, 3)):
        axes.set_ylabel(f"{joint_name} {QUANTITY_NAMES[order]}\n"
                        f"[{quantity_unit(case.units, order)}]")
        axes.grid(alpha=0.3)
    panels[0].legend(loc="best", fontsize="small", ncols=4)
    panels[0].set_title(f"{case.name}: {joint_name} axis, minimum-time plans")
    panels[-1].set_xlabel("time [s]")
    save_figure(figure, path, option)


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
                            label=f"{result.method} ({result.metrics.duration:.2f} s)")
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
