"""One banded linear system for every method of ``methods.py``.

Unknowns are each piece's coefficients in normalized time ``s = τ / h`` ∈ [0, 1]
(``ĉ_i = c_i h^i``), so durations from milliseconds to hours give entries of order one.
Every piece has ``COEFFICIENTS_PER_PIECE = 6`` unknowns; coefficients above a piece's
degree are pinned to zero by a row of their own, which keeps one stride for all methods.
Rows are ordered along the trajectory, so the matrix is banded and LAPACK's banded LU
factors it in O(N); the matrix depends on durations only, so all joints are solved as
right-hand sides.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from math import factorial

import numpy as np
from scipy.linalg import lapack

from .errors import PlanningError
from .methods import MAX_DEGREE, Layout

COEFFICIENTS_PER_PIECE = MAX_DEGREE + 1
_POWERS = np.arange(COEFFICIENTS_PER_PIECE)
# falling factorials i!/(i-m)!: the m-th derivative of s^i at s = 1, zero for i < m
FALLING = np.array([[factorial(i) // factorial(i - m) if i >= m else 0 for i in _POWERS]
                    for m in _POWERS], dtype=float)


@dataclass(frozen=True)
class _Structure:
    """Sparsity and constant parts of the system of one layout (cached per layout)."""

    row: np.ndarray         # (E,) entry rows
    col: np.ndarray         # (E,) entry columns
    base: np.ndarray        # (E,) value before the duration scaling of continuity rows
    piece: np.ndarray       # (E,) piece whose duration scales a continuity entry, -1: none
    other: np.ndarray       # (E,) the neighbour piece across that knot
    order: np.ndarray       # (E,) derivative order m of the entry's row
    position_row: np.ndarray    # (R,) rows whose right-hand side is a via position
    position_point: np.ndarray  # (R,) which via point
    boundary_row: np.ndarray    # (B,) rows whose right-hand side is an imposed derivative
    boundary_piece: np.ndarray  # (B,) first or last piece
    boundary_order: np.ndarray  # (B,) derivative order 1..3
    boundary_end: np.ndarray    # (B,) False: start state, True: end state
    lower: int              # bandwidths
    upper: int

    @property
    def band_index(self) -> np.ndarray:
        """Flat index of each entry in LAPACK's banded storage (2·kl + ku + 1, n)."""
        return (self.lower + self.upper + self.row - self.col) * (self.row.max() + 1) + self.col


class _RowBuilder:
    """Collects rows with a sort key that places them along the trajectory."""

    def __init__(self):
        self.entries: list[tuple] = []   # (key, col, base, piece, other, order) arrays
        self.keys: list[np.ndarray] = []

    def add(self, key, col, base, piece=-1, other=-1, order=0):
        """One row per element of ``key``; ``col``/``base`` are (rows, entries) arrays."""
        key = np.asarray(key, dtype=float)
        first = sum(len(k) for k in self.keys)
        if len(key) == 0:
            return np.zeros(0, dtype=int)
        col, base = np.broadcast_arrays(np.asarray(col), np.asarray(base, dtype=float))
        col = col.reshape(len(key), -1)
        base = base.reshape(len(key), -1)
        piece, other, order = (np.broadcast_to(np.asarray(a).reshape(-1, 1) if np.ndim(a)
                                               else np.asarray(a), col.shape)
                               for a in (piece, other, order))
        self.keys.append(key)
        self.entries.append((np.repeat(np.arange(first, first + len(key)), col.shape[1]),
                             col.ravel(), base.ravel(), piece.ravel(), other.ravel(),
                             order.ravel()))
        return np.arange(first, first + len(key))


@lru_cache(maxsize=64)
def _structure(layout: Layout) -> _Structure:
    pieces = layout.num_pieces
    builder = _RowBuilder()
    last = pieces - 1
    stride = np.arange(pieces) * COEFFICIENTS_PER_PIECE

    # Station keys: station k is the knot before piece k (0: start, P: end); a row's
    # sub-order inside a station keeps positions first, then derivatives by order.
    def key(station, sub):
        return np.asarray(station, dtype=float) * 16 + sub

    position_rows, position_points = [], []
    boundary = []   # (rows, piece, order, end)

    rows = builder.add(key([0], 0), [[0]], [[1.0]])
    position_rows.append(rows)
    position_points.append([0])
    for m in range(1, layout.start_orders + 1):
        rows = builder.add(key([0], m), [[m]], [[factorial(m)]])
        boundary.append((rows, 0, m, False))

    # coefficients above a piece's degree are zero
    for p in range(pieces):
        powers = np.arange(layout.degree[p] + 1, COEFFICIENTS_PER_PIECE)
        if len(powers):
            builder.add(key(np.full(len(powers), p), 8 + powers), stride[p] + powers[:, None],
                        np.ones((len(powers), 1)))

    knots = np.arange(1, pieces)          # knot k joins piece k-1 (left) and piece k
    left, right = knots - 1, knots
    via = layout.via_knot
    point = layout.segment[left] + 1      # via point index at a via knot
    full_row = stride[left][:, None] + _POWERS        # all coefficients of the left piece
    # via knots: the left piece ends on the point, the right piece starts on it
    rows = builder.add(key(knots[via], 0), full_row[via],
                       np.ones((via.sum(), COEFFICIENTS_PER_PIECE)))
    position_rows.append(rows)
    position_points.append(point[via])
    rows = builder.add(key(knots[via], 1), stride[right[via]][:, None], [[1.0]])
    position_rows.append(rows)
    position_points.append(point[via])
    # free knots: the position is continuous
    free = ~via
    builder.add(key(knots[free], 0),
                np.hstack([full_row[free], stride[right[free]][:, None]]),
                np.hstack([np.ones((free.sum(), COEFFICIENTS_PER_PIECE)),
                           -np.ones((free.sum(), 1))]))
    # derivative m continuous: left piece at s = 1 equals right piece at s = 0
    for m in range(1, MAX_DEGREE):
        has = layout.continuity >= m
        count = int(has.sum())
        if not count:
            continue
        builder.add(key(knots[has], 1 + m), full_row[has],
                    np.broadcast_to(FALLING[m], (count, COEFFICIENTS_PER_PIECE)),
                    piece=left[has], other=right[has], order=m)
        builder.add(key(knots[has], 1.5 + m), stride[right[has]][:, None] + m,
                    np.full((count, 1), -factorial(m)),
                    piece=right[has], other=left[has], order=m)

    end_row = stride[last] + _POWERS
    rows = builder.add(key([pieces], 0), end_row[None, :], np.ones((1, COEFFICIENTS_PER_PIECE)))
    position_rows.append(rows)
    position_points.append([layout.segment[last] + 1])
    for m in range(1, layout.end_orders + 1):
        rows = builder.add(key([pieces], m), end_row[None, :], FALLING[m][None, :])
        boundary.append((rows, last, m, True))

    # A continuity row was split in two builder rows (left and right entries) so that
    # each half carries its own scaling; merge them back into one row here.
    # The halves have sub-orders 1+m and 1.5+m; every other key is a whole number.
    unique_keys, row_of_builder_row = np.unique(np.floor(np.concatenate(builder.keys)),
                                                return_inverse=True)
    n = pieces * COEFFICIENTS_PER_PIECE
    if len(unique_keys) != n:
        raise AssertionError(f"{len(unique_keys)} rows for {n} unknowns")
    row, col, base, piece, other, order = (np.concatenate(parts) for parts in
                                           zip(*builder.entries))
    # Derivative rows list every coefficient of a piece, the falling factorial of those
    # below the order being zero: drop them, they would only widen the band.
    nonzero = base != 0
    row, col, base, piece, other, order = (a[nonzero] for a in (row, col, base, piece,
                                                                 other, order))
    row = row_of_builder_row[row]
    b_rows = np.concatenate([r for r, *_ in boundary]) if boundary else np.zeros(0, int)
    return _Structure(
        row=row, col=col.astype(int), base=base, piece=piece.astype(int),
        other=other.astype(int), order=order.astype(int),
        position_row=row_of_builder_row[np.concatenate(position_rows)],
        position_point=np.concatenate(position_points).astype(int),
        boundary_row=row_of_builder_row[b_rows].astype(int),
        boundary_piece=np.array([p for _, p, _, _ in boundary], dtype=int),
        boundary_order=np.array([m for _, _, m, _ in boundary], dtype=int),
        boundary_end=np.array([e for *_, e in boundary], dtype=bool),
        lower=int(np.max(row - col)), upper=int(np.max(col - row)))


@lru_cache(maxsize=64)
def _band_index(layout: Layout) -> np.ndarray:
    return _structure(layout).band_index


# Entries of one block of duration_gradients' terms: below 128 KiB of float64, glibc's
# threshold for serving an allocation by mmap. Larger temporaries, allocated at every
# call, were faulted into memory anew at every call under some allocation orders (16x
# the page faults and 1.35x the time of 5455 at 200 points under 1 PYTHONHASHSEED in 5).
_BLOCK_ENTRIES = 2 ** 14

# How far a piece's duration may move when its ends are placed on the time axis in
# floating point, relative; beyond it the time axis cannot resolve the piece.
PLACEMENT_TOLERANCE = 1e-6


def piece_knots(layout: Layout, durations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Knot times (P+1,) and the piece durations (P,) that are exactly their differences.

    A PPoly evaluates a piece at t - knot, so the piece it holds lasts the difference of
    two floats, not the duration asked for: a 2e-5 s piece at 3e5 s lasts 3e-6 longer.
    Every solve uses the differences (they move a knot by at most half an ulp of its
    time), so the peaks, evaluation, the PPoly and continuity describe one trajectory; a
    timing whose pieces would move by more than PLACEMENT_TOLERANCE is refused.
    """
    nominal = durations[layout.segment] * layout.fraction
    knots = np.empty(len(nominal) + 1)
    knots[0] = 0.0
    np.cumsum(nominal, out=knots[1:])
    if not np.isfinite(knots[-1]):
        raise PlanningError(f"durations: their total {knots[-1]:g} s is not a finite number")
    placed = np.diff(knots)
    moved = np.abs(placed - nominal) > PLACEMENT_TOLERANCE * nominal
    if moved.any():
        piece = int(np.argmax(moved))
        raise PlanningError(
            f"durations: segment {int(layout.segment[piece])} lasts {nominal[piece]:.3g} s at "
            f"{knots[piece]:.3g} s, too short to place in floating point (a piece must last "
            f"at least {np.finfo(float).eps / 2 / PLACEMENT_TOLERANCE:.0e} of its start time)")
    return knots, placed


class System:
    """The factored system of one layout and one set of piece durations."""

    def __init__(self, layout: Layout, durations: np.ndarray):
        self.layout = layout
        self.structure = s = _structure(layout)
        self.piece_durations = piece_knots(layout, durations)[1]
        self.values = self._values()
        banded = np.zeros((2 * s.lower + s.upper + 1,
                           layout.num_pieces * COEFFICIENTS_PER_PIECE))
        banded.flat[_band_index(layout)] = self.values
        self._lu, self._pivots, info = lapack.dgbtrf(banded, s.lower, s.upper)
        if info != 0:
            raise PlanningError("durations: the interpolation system is singular")

    def _values(self) -> np.ndarray:
        # A continuity row is scaled by min(h_left, h_right)^m, so both sides are at
        # most one in size whatever the durations: (h_min / h_own)^m.
        s, h = self.structure, self.piece_durations
        scaled = s.piece >= 0
        own = h[s.piece[scaled]]
        shortest = np.minimum(own, h[s.other[scaled]])
        values = s.base.copy()
        values[scaled] *= (shortest / own) ** s.order[scaled]
        return values

    def solve(self, positions: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray:
        """Normalized coefficients (P, 6, J) for (N, J) positions and (3, J) end states.

        Solved for the positions relative to the first one, which is added back: a constant
        is a solution of its own, and this way a joint that does not move has no rounding
        noise in its derivatives (5 equal points at 0.3 gave jerks of 1e-8 in 1 ms pieces).
        """
        offset = positions[0]
        rhs = self.rhs(positions - offset, start, end)
        x, info = lapack.dgbtrs(self._lu, self.structure.lower, self.structure.upper, rhs,
                                self._pivots)
        x = x.reshape(self.layout.num_pieces, COEFFICIENTS_PER_PIECE, -1)
        x[:, 0] += offset
        return x

    def rhs(self, positions, start, end) -> np.ndarray:
        s = self.structure
        rhs = np.zeros((self.layout.num_pieces * COEFFICIENTS_PER_PIECE, positions.shape[1]))
        rhs[s.position_row] = positions[s.position_point]
        rhs[s.boundary_row] = self._boundary_values(start, end)
        return rhs

    def _boundary_values(self, start, end) -> np.ndarray:
        s = self.structure
        state = np.where(s.boundary_end[:, None], end[s.boundary_order - 1],
                         start[s.boundary_order - 1])
        # the m-th derivative in normalized time is the physical one times h^m
        return state * (self.piece_durations[s.boundary_piece] ** s.boundary_order)[:, None]

    def duration_gradients(self, coefficients: np.ndarray, start, end, cotangents: np.ndarray,
                           joints: np.ndarray, functionals: np.ndarray | None = None
                           ) -> np.ndarray:
        """Gradients by segment duration of linear functionals of the coefficients, (R, S).

        Row r is functional ``functionals[r]`` (default: r) of joint ``joints[r]``:
        Σ_{p,i} cotangents[k, p, i] · coefficients[p, i, j], with cotangents (C, P, 6).
        A functional may be read with several joints (``banded.py`` sums the cotangents
        of distant constraints of different joints into one). Implicit differentiation
        of A(h) x = b(h) in adjoint form: one transposed solve per functional with the
        same factorization. Only continuity rows and imposed-derivative rows depend on h;
        the rows' scaling drops out because those rows vanish at the solution.
        ``cotangents`` is overwritten: the solve runs in place (a large array allocated
        at every call is one more to fault into memory, see _BLOCK_ENTRIES).
        """
        s, h, layout = self.structure, self.piece_durations, self.layout
        groups = _residual_groups(layout)
        if functionals is None:
            functionals = np.arange(len(joints))
        adjoint, info = lapack.dgbtrs(self._lu, s.lower, s.upper,
                                      cotangents.reshape(len(cotangents), -1).T, self._pivots,
                                      trans=1, overwrite_b=True)
        # dR/dh_piece summed per (row, piece): an entry's unscaled value carries
        # h_own^-m, so its derivative is -m/h_own times the entry
        x = coefficients.reshape(layout.num_pieces * COEFFICIENTS_PER_PIECE, -1)
        scaled = s.piece >= 0
        weight = -s.order[scaled] / h[s.piece[scaled]] * self.values[scaled]
        residual = np.zeros((groups.count, x.shape[1]))
        np.add.at(residual, groups.of_entry, weight[:, None] * x[s.col[scaled]])
        residual[groups.boundary] += (-(s.boundary_order / h[s.boundary_piece])[:, None]
                                     * self._boundary_values(start, end))
        # d(ω·x)/dh_piece = -λᵀ dR/dh_piece with λ = A^-T ω, then pieces to segments.
        # A block of rows at a time (_BLOCK_ENTRIES), functional-major: dgbtrs returns λ
        # in Fortran order, where one functional's values are contiguous, and a block's
        # groups are summed per segment along that axis. The whole (group, row) array at
        # once took 3x as long at 1000 points.
        adjoint = adjoint.T
        residual = np.ascontiguousarray((residual * -groups.fraction[:, None]).T)
        gradients = np.zeros((len(joints), groups.num_segments))
        block = max(1, _BLOCK_ENTRIES // max(groups.count, adjoint.shape[1]))
        for begin in range(0, len(joints), block):
            rows = slice(begin, begin + block)
            terms = adjoint.take(functionals[rows], axis=0).take(groups.row, axis=1)
            terms *= residual.take(joints[rows], axis=0)
            gradients[rows, groups.segments] = np.add.reduceat(terms, groups.starts, axis=1)
        return gradients


@dataclass(frozen=True)
class _ResidualGroups:
    """The rows of R = A x - b that depend on a piece duration, one per (row, piece), in
    segment order."""

    count: int
    row: np.ndarray         # (G,) row of each group
    of_entry: np.ndarray    # (E,) group of each h-dependent entry of A
    boundary: np.ndarray    # (B,) group of each imposed-derivative row
    fraction: np.ndarray    # (G,) d h_piece / d h_segment of each group's piece
    segments: np.ndarray    # the segments that have groups, increasing
    starts: np.ndarray      # the first group of each of them
    num_segments: int


@lru_cache(maxsize=64)
def _residual_groups(layout: Layout) -> _ResidualGroups:
    s = _structure(layout)
    scaled = s.piece >= 0
    pairs = np.concatenate([np.stack([s.piece[scaled], s.row[scaled]], axis=1),
                            np.stack([s.boundary_piece, s.boundary_row], axis=1)])
    # sorted by piece, so by segment
    unique, group = np.unique(pairs, axis=0, return_inverse=True)
    group = group.ravel()
    entries = int(scaled.sum())
    piece = unique[:, 0]
    segments, starts = np.unique(layout.segment[piece], return_index=True)
    return _ResidualGroups(len(unique), unique[:, 1], group[:entries], group[entries:],
                           layout.fraction[piece], segments, starts,
                           int(layout.segment[-1]) + 1)
