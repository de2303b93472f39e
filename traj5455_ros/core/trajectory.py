"""A planned joint trajectory: piecewise polynomials in time with exact peaks."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.interpolate import PPoly

from .assembly import W
from .errors import EvaluationError, PlanningError
from .methods import Layout
from .peaks import piece_peaks

# Tolerance on the time range, relative to the duration: a clock that reads the end
# time back through a sum of floats may land a few ulps past it.
_TIME_SLACK = 1e-9
# Parts of a concatenation must meet to this relative precision (rounding of the solves).
_JUNCTION_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Peaks:
    """Per-joint maxima over the whole trajectory, each (J,)."""

    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray

    def as_array(self) -> np.ndarray:
        """(3, J): velocity, acceleration, jerk."""
        return np.stack([self.velocity, self.acceleration, self.jerk])


class Trajectory:
    """Positions q(t) for J joints through N via points, t in [0, duration].

    Built by ``interpolate``; pieces are polynomials of degree ≤ 5 in local time.
    """

    def __init__(self, method: str, layout: Layout, durations: np.ndarray,
                 normalized: np.ndarray):
        self.method = method
        self.layout = layout
        self.durations = durations                       # (N-1,) via-to-via seconds
        self.breakpoints = np.concatenate([[0.0], np.cumsum(durations)])   # (N,)
        self.piece_durations = durations[layout.segment] * layout.fraction  # (P,)
        self.knots = np.concatenate([[0.0], np.cumsum(self.piece_durations)])  # (P+1,)
        self.knots[-1] = self.breakpoints[-1]
        self.normalized = normalized                     # (P, W, J) coefficients in s = τ/h
        local = normalized / self.piece_durations[:, None, None] ** np.arange(W)[:, None]
        self._ppoly = PPoly(local[:, ::-1].transpose(1, 0, 2), self.knots, extrapolate=False)

    @property
    def duration(self) -> float:
        return float(self.breakpoints[-1])

    @property
    def num_joints(self) -> int:
        return self.normalized.shape[2]

    def evaluate(self, t, derivative: int = 0) -> np.ndarray:
        """The derivative-th time derivative at times t: (len(t), J), or (J,) for scalar t."""
        if derivative not in range(W):
            raise EvaluationError(f"derivative: must be 0 to {W - 1}, got {derivative!r}")
        times = np.asarray(t, dtype=float)
        slack = _TIME_SLACK * max(1.0, self.duration)
        if not np.all((times >= -slack) & (times <= self.duration + slack)):
            raise EvaluationError(
                f"t: must lie in [0, {self.duration:g}] s (the trajectory's duration)")
        return self._ppoly(np.clip(times, 0.0, self.duration), nu=derivative)

    def state(self, t: float) -> np.ndarray:
        """(4, J) position, velocity, acceleration and jerk at time t."""
        return np.stack([self.evaluate(t, d) for d in range(4)])

    @cached_property
    def piece_peaks(self) -> tuple[np.ndarray, np.ndarray]:
        """Peak |velocity|, |acceleration|, |jerk| per piece, (3, P, J), and where they
        are (normalized time in the piece, (3, P, J))."""
        return piece_peaks(self.normalized, self.piece_durations)

    def peaks(self) -> Peaks:
        """Exact per-joint maxima of |velocity|, |acceleration| and |jerk|."""
        return Peaks(*self.piece_peaks[0].max(axis=1))

    def as_ppoly(self) -> PPoly:
        """The trajectory as a scipy PPoly (breakpoints ``knots``, values (J,))."""
        return PPoly(self._ppoly.c.copy(), self.knots.copy(), extrapolate=False)

    @classmethod
    def concatenate(cls, parts: list["Trajectory"]) -> "Trajectory":
        """One trajectory running ``parts`` one after the other.

        Each junction is a via knot, continuous up to the derivatives both neighbouring
        ends impose (C3 for methods that impose the jerk): the parts must already meet
        there in position and those derivatives, or this is a PlanningError.
        """
        if not parts:
            raise PlanningError("parts: need at least one trajectory to concatenate")
        method = parts[0].method
        for index, (before, after) in enumerate(zip(parts, parts[1:]), start=1):
            if after.method != method or after.num_joints != before.num_joints:
                raise PlanningError(f"parts[{index}]: method {after.method!r} with "
                                    f"{after.num_joints} joints cannot follow {method!r} "
                                    f"with {before.num_joints}")
            orders = min(before.layout.end_orders, after.layout.start_orders)
            leaving, entering = before.state(before.duration), after.state(0.0)
            scale = np.maximum(np.abs(leaving), np.abs(entering)).max(axis=1, keepdims=True)
            if np.any(np.abs(leaving - entering)[:orders + 1] > _JUNCTION_TOLERANCE
                      * np.maximum(scale[:orders + 1], 1.0)):
                raise PlanningError(f"parts[{index}]: does not start in the state (position "
                                    f"and {orders} derivatives) where parts[{index - 1}] ends")
        layouts = [part.layout for part in parts]
        offsets = np.cumsum([0] + [len(part.durations) for part in parts[:-1]])
        junctions = [min(a.end_orders, b.start_orders) for a, b in zip(layouts, layouts[1:])]
        knots = [layouts[0].via_knot]
        continuity = [layouts[0].continuity]
        for layout, junction in zip(layouts[1:], junctions):
            knots += [[True], layout.via_knot]
            continuity += [[junction], layout.continuity]
        layout = Layout(
            segment=np.concatenate([l.segment + o for l, o in zip(layouts, offsets)]),
            fraction=np.concatenate([l.fraction for l in layouts]),
            degree=np.concatenate([l.degree for l in layouts]),
            via_knot=np.concatenate(knots).astype(bool),
            continuity=np.concatenate(continuity).astype(int),
            start_orders=layouts[0].start_orders, end_orders=layouts[-1].end_orders)
        return cls(method, layout, np.concatenate([part.durations for part in parts]),
                   np.concatenate([part.normalized for part in parts]))
