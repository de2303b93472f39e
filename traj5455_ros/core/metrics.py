"""Smoothness and effort figures of a trajectory, as the paper's comparison tables use them.

Acceleration and jerk integrals are taken of the Euclidean norm over joints, which for a
Cartesian gantry is the end effector's acceleration (the paper's Tables 2 and 3). They
are exact, and the very integrals the time–energy and time–jerk costs minimize
(``costs.Cost.integral``: a quadratic form in each piece's coefficients, no sampling).

Jerk steps are per joint (the quantity the jerk limits bound) and include both ends: the
robot is at rest before t = 0 and after t = T, so a nonzero jerk there is a step too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assembly import COEFFICIENTS_PER_PIECE
from .costs import make_cost
from .errors import PlanningError
from .limits import QUANTITIES
from .peaks import derivative_polynomial
from .trajectory import Peaks, Trajectory

# A step below this fraction of the trajectory's peak jerk is rounding, not a step: the
# banded solve leaves continuity errors around 1e-12 of the peak, while the jerk steps of
# the C2 methods are a sizeable fraction of it.
STEP_TOLERANCE = 1e-6

# ∫‖q̈‖² dt and ∫‖q⃛‖² dt are these costs' integrands
_ACCELERATION_SQUARED = make_cost("time_energy", {})
_JERK_SQUARED = make_cost("time_jerk", {})


@dataclass(frozen=True)
class TrajectoryMetrics:
    """Comparison figures of one trajectory (units: those of the positions, and seconds)."""

    method: str
    duration: float             # s
    peaks: Peaks                # per joint maxima of |velocity|, |acceleration|, |jerk|
    acceleration_integral: float   # ∫‖q̈‖² dt
    jerk_integral: float        # ∫‖q⃛‖² dt
    jerk_step_times: np.ndarray    # (P+1,) every knot, t = 0 and t = T included
    jerk_steps: np.ndarray      # (P+1,) largest per-joint |jerk step| at each of them

    @property
    def rms_acceleration(self) -> float:
        """√(∫‖q̈‖² dt / T)."""
        return float(np.sqrt(self.acceleration_integral / self.duration))

    @property
    def rms_jerk(self) -> float:
        """√(∫‖q⃛‖² dt / T)."""
        return float(np.sqrt(self.jerk_integral / self.duration))

    @property
    def peak_jerk(self) -> float:
        """Largest |jerk| of any joint."""
        return float(self.peaks.jerk.max())

    @property
    def jerk_discontinuities(self) -> int:
        """Knots (ends included) where some joint's jerk steps by more than rounding."""
        return int(np.count_nonzero(self.jerk_steps > STEP_TOLERANCE * self.peak_jerk))

    @property
    def max_jerk_step(self) -> float:
        return float(self.jerk_steps.max())

    @property
    def end_jerk(self) -> float:
        """Largest |jerk| of any joint at t = 0 or t = T: the step from or to rest."""
        return float(max(self.jerk_steps[0], self.jerk_steps[-1]))

    def as_dict(self) -> dict:
        """Plain floats and lists, for JSON (``duration`` under the paper's "execution_time")."""
        return {
            "method": self.method,
            "execution_time": self.duration,
            "rms_acceleration": self.rms_acceleration,
            "acceleration_integral": self.acceleration_integral,
            "rms_jerk": self.rms_jerk,
            "jerk_integral": self.jerk_integral,
            "peak_jerk": self.peak_jerk,
            "jerk_discontinuities": self.jerk_discontinuities,
            "max_jerk_step": self.max_jerk_step,
            "end_jerk": self.end_jerk,
            "peaks": {name: getattr(self.peaks, name).tolist()
                      for name in QUANTITIES},
        }


def _derivative_by_joint(trajectory: Trajectory, order: int) -> np.ndarray:
    """(P, J, 6 - order) coefficients in s of the order-th derivative, times h^order."""
    return derivative_polynomial(np.moveaxis(trajectory.normalized, 1, 2), order)


def _integral(cost, trajectory: Trajectory) -> float:
    return float(cost.integral(trajectory.normalized, trajectory.piece_durations).sum())


def _check_order(order: int, lowest: int) -> None:
    if order not in range(lowest, COEFFICIENTS_PER_PIECE):
        raise PlanningError(f"order: must be {lowest} to {COEFFICIENTS_PER_PIECE - 1}, "
                            f"got {order!r}")


def _piece_ends(trajectory: Trajectory, order: int) -> tuple[np.ndarray, np.ndarray]:
    """The order-th derivative of every piece at its start and at its end, each (P, J)."""
    coefficients = _derivative_by_joint(trajectory, order)
    scale = trajectory.piece_durations[:, None] ** order
    return coefficients[..., 0] / scale, coefficients.sum(axis=-1) / scale


def knot_jumps(trajectory: Trajectory, order: int) -> np.ndarray:
    """(P-1, J) right minus left limit of the order-th derivative at each interior knot."""
    _check_order(order, 0)
    at_start, at_end = _piece_ends(trajectory, order)
    return at_start[1:] - at_end[:-1]


def derivative_steps(trajectory: Trajectory, order: int) -> np.ndarray:
    """(P+1, J) step of the order-th derivative (≥ 1) at every knot, ends against rest.

    Row 0 is the value at t = 0 (the step up from rest), row P the value at t = T
    negated (the step down to rest), the rows between are ``knot_jumps``.
    """
    _check_order(order, 1)
    at_start, at_end = _piece_ends(trajectory, order)
    return np.concatenate([at_start[:1], at_start[1:] - at_end[:-1], -at_end[-1:]])


def trajectory_metrics(trajectory: Trajectory) -> TrajectoryMetrics:
    """Execution time, peaks, exact acceleration and jerk integrals, and jerk steps."""
    return TrajectoryMetrics(
        method=trajectory.method,
        duration=trajectory.duration,
        peaks=trajectory.peaks(),
        acceleration_integral=_integral(_ACCELERATION_SQUARED, trajectory),
        jerk_integral=_integral(_JERK_SQUARED, trajectory),
        jerk_step_times=trajectory.knots.copy(),
        jerk_steps=np.abs(derivative_steps(trajectory, 3)).max(axis=1),
    )
