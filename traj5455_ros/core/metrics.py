"""Smoothness and effort figures of a trajectory, as the paper's comparison tables use them.

Acceleration and jerk integrals are taken of the Euclidean norm over joints, which for a
Cartesian gantry is the end effector's acceleration (the paper's Tables 2 and 3). They
are exact: each piece is a polynomial, so ∫ p(s)² ds over [0, 1] is a quadratic form in
its coefficients with the Hilbert matrix 1/(i + k + 1) — no sampling.

Jerk steps are per joint (the quantity the jerk limits bound) and include both ends: the
robot is at rest before t = 0 and after t = T, so a nonzero jerk there is a step too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assembly import W
from .errors import PlanningError
from .peaks import derivative_polynomial
from .trajectory import Peaks, Trajectory

# A step below this fraction of the trajectory's peak jerk is rounding, not a step: the
# banded solve leaves continuity errors around 1e-12 of the peak, while the jerk steps of
# the C2 methods are a sizeable fraction of it.
STEP_TOLERANCE = 1e-6

_HILBERT = 1.0 / (np.arange(W)[:, None] + np.arange(W)[None, :] + 1.0)


@dataclass(frozen=True)
class TrajectoryMetrics:
    """Comparison figures of one trajectory (units: those of the positions, and seconds)."""

    method: str
    execution_time: float       # s
    peaks: Peaks                # per joint maxima of |velocity|, |acceleration|, |jerk|
    acceleration_integral: float   # ∫‖q̈‖² dt
    jerk_integral: float        # ∫‖q⃛‖² dt
    jerk_step_times: np.ndarray    # (P+1,) every knot, t = 0 and t = T included
    jerk_steps: np.ndarray      # (P+1,) largest per-joint |jerk step| at each of them

    @property
    def rms_acceleration(self) -> float:
        """√(∫‖q̈‖² dt / T)."""
        return float(np.sqrt(self.acceleration_integral / self.execution_time))

    @property
    def rms_jerk(self) -> float:
        """√(∫‖q⃛‖² dt / T)."""
        return float(np.sqrt(self.jerk_integral / self.execution_time))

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
        """Plain floats and lists, for JSON."""
        return {
            "method": self.method,
            "execution_time": self.execution_time,
            "rms_acceleration": self.rms_acceleration,
            "acceleration_integral": self.acceleration_integral,
            "rms_jerk": self.rms_jerk,
            "jerk_integral": self.jerk_integral,
            "peak_jerk": self.peak_jerk,
            "jerk_discontinuities": self.jerk_discontinuities,
            "max_jerk_step": self.max_jerk_step,
            "end_jerk": self.end_jerk,
            "peaks": {name: getattr(self.peaks, name).tolist()
                      for name in ("velocity", "acceleration", "jerk")},
        }


def _derivative_by_joint(trajectory: Trajectory, order: int) -> np.ndarray:
    """(P, J, W - order) coefficients in s of the order-th derivative, times h^order."""
    return derivative_polynomial(np.moveaxis(trajectory.normalized, 1, 2), order)


def squared_norm_integral(trajectory: Trajectory, order: int) -> float:
    """Exact ∫₀ᵀ ‖d^order q / dt^order‖² dt, the norm taken over joints."""
    if order not in range(1, W):
        raise PlanningError(f"order: must be 1 to {W - 1}, got {order!r}")
    coefficients = _derivative_by_joint(trajectory, order)
    size = coefficients.shape[-1]
    per_piece = np.einsum("pji,ik,pjk->p", coefficients, _HILBERT[:size, :size], coefficients)
    # d^m q/dt^m = p(s) / h^m with dt = h ds, so each piece contributes ∫p² ds / h^(2m-1)
    return float(np.sum(per_piece / trajectory.piece_durations ** (2 * order - 1)))


def derivative_steps(trajectory: Trajectory, order: int) -> np.ndarray:
    """(P+1, J) step of the order-th derivative at every knot, ends against rest.

    Row 0 is the value at t = 0 (a step up from rest), row P the value at t = T negated
    (the step down to rest), rows in between right limit minus left limit.
    """
    if order not in range(1, W):
        raise PlanningError(f"order: must be 1 to {W - 1}, got {order!r}")
    coefficients = _derivative_by_joint(trajectory, order)
    scale = trajectory.piece_durations[:, None] ** order
    at_start = coefficients[..., 0] / scale          # each piece at s = 0, (P, J)
    at_end = coefficients.sum(axis=-1) / scale       # each piece at s = 1
    zero = np.zeros((1, trajectory.num_joints))
    return np.concatenate([at_start, zero]) - np.concatenate([zero, at_end])


def trajectory_metrics(trajectory: Trajectory) -> TrajectoryMetrics:
    """Execution time, peaks, exact acceleration and jerk integrals, and jerk steps."""
    return TrajectoryMetrics(
        method=trajectory.method,
        execution_time=trajectory.duration,
        peaks=trajectory.peaks(),
        acceleration_integral=squared_norm_integral(trajectory, 2),
        jerk_integral=squared_norm_integral(trajectory, 3),
        jerk_step_times=trajectory.knots.copy(),
        jerk_steps=np.abs(derivative_steps(trajectory, 3)).max(axis=1),
    )
