"""The constraint Jacobian as a sparse band, from compressed adjoint solves.

A peak ratio is a functional of one piece's coefficients, and on methods whose
interpolation response decays along the path (5555's interior decays by 0.43 per via
point) its gradient by the durations is negligible beyond ``band`` segments. Constraints
of the same joint and order whose segments are at least 2·band + 1 apart then share one
adjoint solve: their cotangents are summed, and each reads its own gradient off the
window of ``band`` segments around it, where the others' responses have decayed. The
number of solves is bounded by 3·J·(2·band + 1)·(pieces per segment), whatever N, and
the memory is linear in N (functionals are solved in chunks).

An inexact band changes only the linear model the solver steps on, never the peaks it
checks, so the optimum it converges to is still the one of the exact peaks.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix

from ..assembly import COEFFICIENTS_PER_PIECE
from .model import TimingPoint

# Entries of a chunk of cotangents (functionals × pieces × 6): bounds the memory of one
# Jacobian whatever N (128 MiB of float64).
_CHUNK_ENTRIES = 2 ** 24


def banded_ratio_jacobian(point: TimingPoint, ids: np.ndarray, band: int) -> csr_matrix:
    """(C, S) sparse d ratio[ids] / d log durations, zero beyond ``band`` segments of each
    constraint's own segment (exact when 2·band + 1 ≥ S)."""
    problem, layout = point.problem, point.problem.layout
    segments = problem.num_segments
    order, piece, joint = np.unravel_index(ids, point.ratios.shape)
    segment = layout.segment[piece]
    period = 2 * band + 1
    # rank of a piece inside its segment: pieces of one segment never share a solve
    first_piece = np.searchsorted(layout.segment, segment)
    rank = piece - first_piece
    key = ((joint * 3 + order) * (int(rank.max()) + 1) + rank) * period + segment % period
    keys, functional = np.unique(key, return_inverse=True)
    functional = functional.ravel()
    basis = point._peak_basis(ids)
    offsets = np.arange(-min(band, segments), min(band, segments) + 1)
    columns = segment[:, None] + offsets
    inside = (columns >= 0) & (columns < segments)
    columns = np.clip(columns, 0, segments - 1)
    values = np.zeros(columns.shape)
    joint_of = np.zeros(len(keys), dtype=int)
    joint_of[functional] = joint
    if point.system is not None:
        chunk = max(1, _CHUNK_ENTRIES // (layout.num_pieces * COEFFICIENTS_PER_PIECE))
        for begin in range(0, len(keys), chunk):
            members = np.flatnonzero((functional >= begin) & (functional < begin + chunk))
            count = min(chunk, len(keys) - begin)
            cotangents = np.zeros((count, layout.num_pieces, COEFFICIENTS_PER_PIECE))
            np.add.at(cotangents, (functional[members] - begin, piece[members]), basis[members])
            gradients = point.system.duration_gradients(
                point.coefficients, point.start, point.end, cotangents,
                joint_of[begin:begin + count])
            values[members] = gradients[functional[members][:, None] - begin, columns[members]]
    # the explicit power of h in a physical peak, 1/h_p^m, on its own segment
    own = offsets == 0
    values[:, own] -= ((order + 1) * point.ratios.ravel()[ids] / point.piece_durations[piece]
                       * layout.fraction[piece])[:, None]
    values *= point.durations[columns]          # by log duration
    rows = np.broadcast_to(np.arange(len(ids))[:, None], columns.shape)
    return csr_matrix((values[inside], (rows[inside], columns[inside])),
                      shape=(len(ids), segments))
