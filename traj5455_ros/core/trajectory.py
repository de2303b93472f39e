"""A planned joint trajectory: piecewise polynomials in time with exact peaks."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache
from numbers import Integral

import numpy as np
from scipy.interpolate import PPoly

from .assembly import COEFFICIENTS_PER_PIECE, FALLING, piece_knots
from .errors import EvaluationError, PlanningError
from .inputs import as_float_array
from .methods import Layout
from .peaks import peak_values

# Tolerance on the time range, relative to the duration: a clock that reads the end
# time back through a sum of floats may land a few ulps past it.
_TIME_SLACK = 1e-9
# Parts of a concatenation must meet to this relative precision (rounding of the solves).
_JUNCTION_TOLERANCE = 1e-9
# Position to jerk must be continuous to this precision, relative to the peaks beside each
# knot (to the joint's largest position for positions), as evaluate and the PPoly give them.
CONTINUITY_TOLERANCE = 1e-9
_CHECKED_ORDERS = 4     # position, velocity, acceleration, jerk
# Evaluation error per unit of the magnitude of the terms summed: measured up to 0.3 ulp
# on the worst accepted and refused timings, with margin.
_EVALUATION_ROUNDING = 8 * np.finfo(float).eps
# Motion this small next to the joint's largest (1e-26 m in a 5e-8 s piece of a 0.05 m
# move) is rounding noise of the solve, not a place where continuity can be relative.
_NEGLIGIBLE = 1e-15
# Normalized values this small have no relative precision left (subnormal products):
# motion of 1e-300 m is no motion, and its rounding breaks nothing.
_SUBNORMAL = np.finfo(float).tiny / np.finfo(float).eps


def _end_sums() -> np.ndarray:
    """(13, 12) on [ĉ; |ĉ|]: derivatives 0-3 at s = 1, the magnitudes of their terms,
    derivatives 0-3 at s = 0, and the position at s = 1/2."""
    falling = FALLING[:_CHECKED_ORDERS]
    none = np.zeros_like(falling)
    starts = np.zeros_like(falling)
    np.fill_diagonal(starts, np.diagonal(falling))
    middle = 0.5 ** np.arange(COEFFICIENTS_PER_PIECE)
    return np.block([[falling, none], [none, falling], [starts, none],
                     [middle, np.zeros(COEFFICIENTS_PER_PIECE)]])


_END_SUMS = _end_sums()


@lru_cache(maxsize=256)
def _joined_orders(layout: Layout) -> np.ndarray:
    """(orders, P, 1): where a piece's end must meet the next piece (up to the knot's
    continuity) or the imposed end state (the last piece)."""
    joined = np.append(layout.continuity, layout.end_orders)
    return (np.arange(_CHECKED_ORDERS)[:, None] <= joined[None, :])[:, :, None]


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
                 normalized: np.ndarray, end_state: np.ndarray | None = None):
        """``end_state`` (1 + layout.end_orders, J): the position and derivatives imposed
        at the end, checked against the last piece when given."""
        self.method = method
        self.layout = layout
        self.durations = durations                       # (N-1,) via-to-via seconds
        # (P+1,) and (P,): the pieces last exactly the differences of their knots
        self.knots, self.piece_durations = piece_knots(layout, durations)
        via = np.concatenate([[0], 1 + np.flatnonzero(layout.via_knot), [layout.num_pieces]])
        self.breakpoints = self.knots[via]               # (N,) via point times
        self.normalized = normalized                     # (P, 6, J) coefficients in s = τ/h
        with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
            local = (normalized / self.piece_durations[:, None, None]
                     ** np.arange(COEFFICIENTS_PER_PIECE)[:, None])
        if not np.isfinite(local).all():
            piece = int(np.argmax(~np.isfinite(local).all(axis=(1, 2))))
            raise PlanningError(
                f"durations: segment {int(layout.segment[piece])} lasts "
                f"{self.piece_durations[piece]:.3g} s, too short for its polynomial in "
                f"seconds to be a floating-point number")
        self._check_continuity(end_state)
        self._ppoly = PPoly(local[:, ::-1].transpose(1, 0, 2), self.knots, extrapolate=False)

    def _check_continuity(self, end_state: np.ndarray | None) -> None:
        """Refuse a timing whose polynomials cancel beyond what floating point can hold.

        A piece's value of derivative m near its end is a sum of terms, and evaluating it
        (here, in evaluate, in the PPoly) errs by a few ulps of the terms' magnitudes.
        Where durations side by side differ by 1e5 or more, or 5455's undamped mode grows
        along an uneven timing, terms of 1e12 sum to 1: the pieces then no longer meet
        to CONTINUITY_TOLERANCE of the values beside each knot (or to _NEGLIGIBLE of the
        joint's largest value, where the values beside a knot are smaller still).
        """
        h = self.piece_durations
        pieces, _, joints = self.normalized.shape
        orders = _CHECKED_ORDERS
        # coefficient-major (6, P·J) and its magnitudes: every sum below in one product
        rows = np.moveaxis(self.normalized, 1, 0).reshape(COEFFICIENTS_PER_PIECE, -1)
        magnitudes = np.abs(rows)
        sums = (_END_SUMS @ np.concatenate([rows, magnitudes])).reshape(-1, pieces, joints)
        # (orders, P, J) in seconds: each derivative at the piece's end, the magnitude of
        # the terms summed for it, and what the piece starts with
        per_second = h[None, :, None] ** -np.arange(orders)[:, None, None]
        ends = sums[:orders] * per_second
        starts = sums[2 * orders:3 * orders] * per_second
        # rounding, and what the solve misses at each knot and at the imposed end state
        error = _EVALUATION_ROUNDING * sums[orders:2 * orders] * per_second
        error[:, :-1] += np.abs(ends[:, :-1] - starts[:, 1:])
        if end_state is not None:
            error[:len(end_state), -1] += np.abs(ends[:len(end_state), -1] - end_state)
        # |q| at both ends and the middle (at most its largest over the piece), the peaks
        position = np.abs(sums[[0, 2 * orders, 3 * orders]]).max(axis=0)
        values = np.concatenate([position[None], self.piece_peaks])
        beside = values.copy()
        np.maximum(values[:, :-1], values[:, 1:], out=beside[:, :-1])
        np.maximum(beside, _NEGLIGIBLE * values.max(axis=1, keepdims=True), out=beside)
        # the solve leaves each coefficient a few ulps of its piece's largest one off: what
        # that makes of derivative m beside a knot is rounding, not a break (a straight
        # line at constant speed: accelerations of 1e-8 whose knots meet to 1e-14 of 2.4)
        solved = (_EVALUATION_ROUNDING * magnitudes.max(axis=0).reshape(pieces, joints)
                  * per_second)
        np.maximum(solved[:, :-1], solved[:, 1:], out=solved[:, :-1])
        allowed = np.maximum(CONTINUITY_TOLERANCE * beside, solved)
        broken = (_joined_orders(self.layout)
                  & (error > allowed + _SUBNORMAL * per_second))
        if broken.any():
            order, piece, joint = np.unravel_index(np.argmax(broken), broken.shape)
            neighbours = h[max(piece - 1, 0):piece + 2]
            raise PlanningError(
                f"durations: too uneven for floating point: rounding breaks continuity by "
                f"more than {CONTINUITY_TOLERANCE:g} at the end of segment "
                f"{int(self.layout.segment[piece])} ({h[piece]:.3g} s, beside "
                f"{neighbours.min():.3g} to {neighbours.max():.3g} s; derivative {order} of "
                f"joint {joint})")

    def __repr__(self) -> str:
        return (f"Trajectory(method={self.method!r}, via_points={len(self.breakpoints)}, "
                f"joints={self.num_joints}, duration={self.duration:.6g} s)")

    def __call__(self, t, nu: int = 0) -> np.ndarray:
        """``evaluate(t, nu)``, called as scipy's PPoly is."""
        return self.evaluate(t, nu)

    @property
    def duration(self) -> float:
        """Total time from the first via point to the last, seconds."""
        return float(self.breakpoints[-1])

    @property
    def num_joints(self) -> int:
        return self.normalized.shape[2]

    def evaluate(self, t, derivative: int = 0) -> np.ndarray:
        """The derivative-th time derivative at times t: (len(t), J), or (J,) for scalar t."""
        if not (isinstance(derivative, Integral) and 0 <= derivative < COEFFICIENTS_PER_PIECE):
            raise EvaluationError(f"derivative: must be an integer 0 to "
                                  f"{COEFFICIENTS_PER_PIECE - 1}, got {derivative!r}")
        return self._ppoly(self._within_duration(t), nu=derivative)

    def derivatives(self, t, count: int) -> np.ndarray:
        """Position and the next ``count`` - 1 derivatives at times t: (count, len(t), J),
        or (count, J) for scalar t. Checks t once: the stream and the supervision evaluate
        hundreds of times a second, and the check costs more than the evaluation."""
        times = self._within_duration(t)
        return np.stack([self._ppoly(times, nu=order) for order in range(count)])

    def kinematics(self, t: float) -> np.ndarray:
        """(4, J) position, velocity, acceleration and jerk at time t."""
        return self.derivatives(t, 4)

    def _within_duration(self, t):
        slack = _TIME_SLACK * max(1.0, self.duration)
        if type(t) is float and -slack <= t <= self.duration + slack:
            return min(max(t, 0.0), self.duration)    # a single time: no array needed
        times = as_float_array(t, "t", EvaluationError)
        if not np.all((times >= -slack) & (times <= self.duration + slack)):
            raise EvaluationError(
                f"t: must lie in [0, {self.duration:g}] s (the trajectory's duration)")
        return np.clip(times, 0.0, self.duration)

    @cached_property
    def piece_peaks(self) -> np.ndarray:
        """Peak |velocity|, |acceleration|, |jerk| per piece, (3, P, J)."""
        return peak_values(self.normalized, self.piece_durations)

    def peaks(self) -> Peaks:
        """Exact per-joint maxima of |velocity|, |acceleration| and |jerk|."""
        return Peaks(*self.piece_peaks.max(axis=1))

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
            leaving, entering = before.kinematics(before.duration), after.kinematics(0.0)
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
