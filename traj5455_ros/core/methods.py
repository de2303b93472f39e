"""Interpolation methods as data: how each cuts the via segments into polynomial pieces.

Every method here is a piecewise polynomial that passes through the via points, is
continuous up to a given derivative at each knot, and takes a number of imposed
derivatives (velocity, acceleration, jerk) at each end. The counts always balance
(unknown coefficients = conditions), so for given durations the trajectory is unique
and one assembly engine (``assembly.py``) solves all of them.

A knot is either a via point (position imposed) or a free knot inside a segment
(position only continuous). Free knots serve two purposes: the extra knots of the
cubic and quintic B-splines that make room for the end conditions, and the
short-sequence layout described in ``_split_layout``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import numpy as np

from .errors import PlanningError

MAX_DEGREE = 5


@dataclass(frozen=True, eq=False)   # hashed by identity: one cached instance per layout
class Layout:
    """Pieces of one method for a given number of segments (P pieces, P - 1 knots)."""

    segment: np.ndarray     # (P,) index of the via segment each piece lies in
    fraction: np.ndarray    # (P,) the piece's share of that segment's duration
    degree: np.ndarray      # (P,) polynomial degree of each piece
    via_knot: np.ndarray    # (P-1,) True where the knot is a via point
    continuity: np.ndarray  # (P-1,) highest derivative continuous at each knot
    start_orders: int       # derivatives imposed at the start (2: v, a; 3: v, a, j)
    end_orders: int

    @property
    def num_pieces(self) -> int:
        return len(self.degree)


@dataclass(frozen=True)
class Method:
    """A method by name: derivatives it imposes at each end, and its pieces per length."""

    name: str
    start_orders: int
    end_orders: int
    _pieces: Callable[[int], tuple[list, list, list]]  # segments -> degrees, splits, continuity

    def layout(self, num_segments: int) -> Layout:
        return _layout(self.name, num_segments)


def _uniform(num_segments: int, degrees: list[int], continuity: int) -> tuple:
    return degrees, [1] * num_segments, [continuity] * (num_segments - 1)


def _split_layout(num_segments: int, degree: int, start_orders: int, end_orders: int,
                  splits: int = 2) -> tuple:
    """Pieces of one degree, every segment cut in equal parts, uniform continuity.

    For sequences too short for a method's own pattern (5455 on 2 or 3 via points):
    the lowest continuity that makes the count balance, e.g. two quintics joined C3
    for two via points. Exact interpolation and the boundary state are kept.
    """
    pieces = num_segments * splits
    free_knots = num_segments * (splits - 1)
    via_knots = num_segments - 1
    # (degree+1)·P = 2 + start + end + via·(2 + c) + free·(1 + c), solved for c
    continuity, remainder = divmod(
        (degree + 1) * pieces - 2 - start_orders - end_orders - 2 * via_knots - free_knots,
        via_knots + free_knots)
    assert remainder == 0 and continuity < degree, "unbalanced split layout"
    return [degree] * pieces, [splits] * num_segments, [continuity] * (pieces - 1)


def _pieces_5455(s: int) -> tuple:
    if s < 3:
        return _split_layout(s, 5, 3, 3)
    return _uniform(s, [5] + [4] * (s - 3) + [5, 5], 3)


def _pieces_545(s: int) -> tuple:
    if s < 2:
        return _split_layout(s, 5, 3, 2)
    return _uniform(s, [5] + [4] * (s - 2) + [5], 3)


def _pieces_5555(s: int) -> tuple:
    if s < 3:
        return _split_layout(s, 5, 3, 3)
    # C4 (the interpolating quintic spline, whose recurrence decays) except at the first
    # and last interior via points, where C3 frees the two conditions for the end jerks.
    return [5] * s, [1] * s, [3] + [4] * (s - 3) + [3]


def _pieces_434(s: int) -> tuple:
    if s < 2:
        return _split_layout(s, 4, 2, 2)
    return _uniform(s, [4] + [3] * (s - 2) + [4], 2)


def _pieces_445(s: int) -> tuple:
    return _uniform(s, [4] * (s - 1) + [5], 3)


def _bspline_pieces(degree: int, continuity: int) -> Callable[[int], tuple]:
    """A spline with one extra (free) knot in the first and the last segment.

    The extra knots carry the two conditions an interpolating spline lacks to impose
    the end state; on a single segment, two extra knots split it in thirds.
    """
    def pieces(s: int) -> tuple:
        splits = [3] if s == 1 else [2] + [1] * (s - 2) + [2]
        num_pieces = sum(splits)
        return [degree] * num_pieces, splits, [continuity] * (num_pieces - 1)
    return pieces


METHODS: dict[str, Method] = {m.name: m for m in [
    Method("5455", 3, 3, _pieces_5455),     # quintic, quartics, two quintics (the paper)
    Method("545", 3, 2, _pieces_545),       # quintic, quartics, quintic
    Method("5555", 3, 3, _pieces_5555),     # quintics, C4 inside: no undamped mode
    Method("434", 2, 2, _pieces_434),       # Ho & Cook
    Method("445", 2, 2, _pieces_445),       # Petrinec & Kovacic
    Method("spl3j", 2, 2, _bspline_pieces(3, 2)),
    Method("bspl5j", 3, 3, _bspline_pieces(5, 4)),   # Gasparetto & Zanotto
]}

# The methods that impose velocity, acceleration and jerk at both ends: they start and end
# without a jerk step, and a cycle of them joins itself jerk-continuously.
JERK_AT_BOTH_ENDS = tuple(name for name, method in METHODS.items()
                          if method.start_orders == 3 and method.end_orders == 3)


def get_method(name: str) -> Method:
    try:
        return METHODS[str(name)]
    except KeyError:
        raise PlanningError(
            f"method: unknown method {name!r}; choose one of {', '.join(METHODS)}") from None


@lru_cache(maxsize=256)
def _layout(name: str, num_segments: int) -> Layout:
    method = METHODS[name]
    degrees, splits, continuity = method._pieces(num_segments)
    splits = np.asarray(splits)
    segment = np.repeat(np.arange(num_segments), splits)
    via_knot = np.diff(segment) > 0
    layout = Layout(segment=segment, fraction=1.0 / splits[segment],
                    degree=np.asarray(degrees), via_knot=via_knot,
                    continuity=np.asarray(continuity),
                    start_orders=method.start_orders, end_orders=method.end_orders)
    unknowns = int(np.sum(layout.degree + 1))
    conditions = (2 + layout.start_orders + layout.end_orders
                  + int(np.sum(np.where(via_knot, 2, 1) + layout.continuity)))
    assert unknowns == conditions, f"{name}: {unknowns} unknowns, {conditions} conditions"
    for array in (segment, layout.fraction, layout.degree, via_knot, layout.continuity):
        array.setflags(write=False)
    return layout
