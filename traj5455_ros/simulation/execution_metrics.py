"""How a closed-loop run went: time, end-effector vibration, tracking, arrival.

Vibration figures take the Euclidean norm of the end effector's acceleration over the
axes (for a Cartesian gantry, the magnitude of its acceleration vector), sampled at the
gantry's state rate:

* RMS and peak over the motion, from its start to its planned end (``arrival``);
* residual vibration: the peak in the ``window`` seconds after arrival, when the plan is
  at rest and whatever the end effector still does is oscillation the motion left behind.

The tracking error is the largest |plan − true position| over joints and over the plan's
samples, the gantry's position interpolated linearly at the plan's sample times (its
curvature error, below ~1e-5 m at 200 Hz and 2.4 m/s², is far below the servo's lag).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..runtime.outcome import Outcome
from .closed_loop import SETTLE_TIME, ClosedLoopRun

__all__ = ["ExecutionMetrics", "execution_metrics"]


@dataclass(frozen=True)
class ExecutionMetrics:
    """Figures of one completed run (SI units). ``final_error``: largest |position − last
    via point| over joints at the end of the run."""

    method: str
    duration: float
    rms_acceleration: float
    peak_acceleration: float
    residual_vibration: float
    tracking_error: float
    final_error: float

    def as_dict(self) -> dict:
        """For JSON: ``duration`` under the paper's "execution_time", as TrajectoryMetrics."""
        fields = {name: getattr(self, name) for name in self.__dataclass_fields__}
        return {"execution_time" if name == "duration" else name: value
                for name, value in fields.items()}


def _norm(values: np.ndarray) -> np.ndarray:
    return np.sqrt(np.sum(values ** 2, axis=1))


def execution_metrics(run: ClosedLoopRun, target: np.ndarray,
                      window: float = SETTLE_TIME) -> ExecutionMetrics:
    """Metrics of ``run``, whose last via point is ``target`` (J,) in its joint order.

    Raises ValueError when the run did not complete (nothing to score) or its record
    does not cover ``window`` seconds after arrival.
    """
    if run.outcome is not Outcome.COMPLETED:
        raise ValueError(f"{run.method}: the request ended {run.outcome and run.outcome.value}"
                         f" ({run.reason}); nothing to score")
    start, arrival = run.start_time, run.end_time
    if run.times[-1] < arrival + window - 0.5 * run.gantry_step:
        raise ValueError(f"window: the run was recorded {run.times[-1] - arrival:g} s after "
                         f"arrival, less than {window:g} s")
    magnitude = _norm(run.end_effector_acceleration)
    motion = (run.times >= start) & (run.times <= arrival)
    residual = (run.times > arrival) & (run.times <= arrival + window)
    measured = np.column_stack([np.interp(run.plan_times, run.times, run.positions[:, joint])
                                for joint in range(run.positions.shape[1])])
    return ExecutionMetrics(
        method=run.method,
        duration=arrival - start,
        rms_acceleration=float(np.sqrt(np.mean(magnitude[motion] ** 2))),
        peak_acceleration=float(magnitude[motion].max()),
        residual_vibration=float(magnitude[residual].max()),
        tracking_error=float(np.abs(run.plan_positions - measured).max()),
        final_error=float(np.abs(run.positions[-1] - np.asarray(target)).max()),
    )
