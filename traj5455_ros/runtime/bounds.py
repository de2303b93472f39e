"""What a request may cost the node: via points, duration, plan samples, compute time.

A well-formed request can still ask for more than the node can hold: a 1e12 m move at
0.225 m/s lasts 4e12 s, and ~/planned_trajectory sampled at publish_rate would need
petabytes. Such requests are refused with a reason naming the request field and the
bound, as early as the bound can be known:

* on arrival, before any planning: the number of via points (``max_via_points``), the
  given timing's last ``time_from_start``, or — for minimum time — a lower bound of the
  duration: every segment takes at least its largest displacement over its joint's
  velocity limit (``max_duration``, and the ~/planned_trajectory points that duration
  needs at publish_rate, ``max_planned_trajectory_points``);
* when its job is built, the same lower bound with the start position prepended;
* when planned, the plan's actual duration, before anything is sampled.

``max_compute_time`` is enforced twice: the optimizer abandons a plan past it at its next
evaluation (``core.timing``'s ``PlanningAbandoned``), which is what stops a thread worker,
and the worker kills a process still computing then (``worker.py``), which also catches a
plan stuck in one long step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.errors import PlanningError


@dataclass(frozen=True)
class PlanBounds:
    """``sample_period`` of ~/planned_trajectory (1/publish_rate); the bounds as the
    parameters of the same names."""

    sample_period: float
    max_via_points: int
    max_duration: float
    max_planned_trajectory_points: int
    max_compute_time: float

    @classmethod
    def of(cls, parameters) -> "PlanBounds":
        """The bounds of a ``PlannerParameters``."""
        return cls(parameters.period, parameters.max_via_points, parameters.max_duration,
                   parameters.max_planned_trajectory_points, parameters.max_compute_time)

    def sample_count(self, duration: float) -> float:
        """Points of a plan of ``duration`` s sampled every period, its exact end included."""
        return np.floor(duration / self.sample_period) + 2

    def check_point_count(self, count: int) -> None:
        if count > self.max_via_points:
            raise PlanningError(f"points: {count} via points, beyond max_via_points "
                                f"{self.max_via_points}")

    def check_duration(self, duration: float, field: str, what: str) -> None:
        """PlanningError naming ``field`` when a motion of ``duration`` s (``what`` says
        how it is known) exceeds max_duration or max_planned_trajectory_points."""
        if not duration <= self.max_duration:       # also NaN
            raise PlanningError(f"{field}: {what} {duration:.4g} s, beyond max_duration "
                                f"{self.max_duration:g} s")
        samples = self.sample_count(duration)
        if samples > self.max_planned_trajectory_points:
            raise PlanningError(
                f"{field}: {what} {duration:.4g} s, whose ~/planned_trajectory at "
                f"{1 / self.sample_period:g} Hz would hold {samples:.0f} points, beyond "
                f"max_planned_trajectory_points {self.max_planned_trajectory_points}")

    def check_positions(self, positions: np.ndarray, max_velocity: np.ndarray,
                        field: str) -> None:
        """The minimum-time lower bound of (N, J) ``positions`` against the bounds."""
        self.check_duration(minimum_duration(positions, max_velocity), field,
                            "at max_velocity the via points take at least")


def minimum_duration(positions: np.ndarray, max_velocity: np.ndarray) -> float:
    """A lower bound of the time through (N, J) ``positions`` in order: each segment takes
    at least its largest |displacement| / velocity limit; inf when that overflows."""
    with np.errstate(over="ignore", invalid="ignore"):
        steps = np.abs(np.diff(positions, axis=0)) / max_velocity
        total = float(np.sum(np.max(steps, axis=1))) if len(steps) else 0.0
    return np.inf if np.isnan(total) else total
