"""The constraint Jacobian as a sparse band, from compressed adjoint solves.

A peak ratio is a functional of one piece's coefficients, and on methods whose
interpolation response decays along the path (5555's interior decays by 0.43 per via
point) its gradient by the durations is negligible beyond ``band`` segments. Constraints
whose segments are at least 2·band + 1 apart then share one adjoint solve, whatever
their joint and order: their cotangents are summed, and each reads its own gradient,
with its own joint's coefficients, off the window of ``band`` segments around it, where
the others' responses have decayed. Constraints sorted by segment are coloured
round-robin with as many colours as the most constraints within any 2·band + 1
segments, the fewest that keep every colour's members that far apart: a few dozen
solves for the near-active constraints of the LP, whatever N, and the memory is linear
in N (colours are solved in chunks).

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


def _colours(segment: np.ndarray, spacing: int) -> tuple[np.ndarray, int]:
    """A colour per constraint such that constraints of one colour lie at least
    ``spacing`` segments apart, and the number of colours.

    In segment order, constraint i and i + K are that far apart when no ``spacing``
    consecutive segments hold more than K constraints, so colour = rank mod K.
    """
    order = np.argsort(segment, kind="stable")
    ordered = segment[order]
    colours = int((np.searchsorted(ordered, ordered + spacing)
                   - np.arange(len(ordered))).max())
    colour = np.empty(len(segment), dtype=int)
    colour[order] = np.arange(len(segment)) % colours
    return colour, colours


def banded_ratio_jacobian(point: TimingPoint, ids: np.ndarray, band: int,
                          locations: np.ndarray | None = None,
                          ratios: np.ndarray | None = None) -> csr_matrix:
    """(C, S) sparse d ratio[ids] / d log durations, zero beyond ``band`` segments of each
    constraint's own segment (exact when 2·band + 1 ≥ S). ``locations`` and ``ratios``
    (C,): read each row at that extreme of its constraint instead of the peak's."""
    problem, layout = point.problem, point.problem.layout
    segments = problem.num_segments
    order, piece, joint = np.unravel_index(ids, point.ratios.shape)
    segment = layout.segment[piece]
    colour, colours = _colours(segment, 2 * band + 1)
    basis = point._peak_basis(ids, locations)
    if ratios is None:
        ratios = point.ratios.ravel()[ids]
    offsets = np.arange(-min(band, segments), min(band, segments) + 1)
    columns = segment[:, None] + offsets
    inside = (columns >= 0) & (columns < segments)
    columns = np.clip(columns, 0, segments - 1)
    values = np.zeros(columns.shape)
    if point.system is not None:
        chunk = max(1, _CHUNK_ENTRIES // (layout.num_pieces * COEFFICIENTS_PER_PIECE))
        for begin in range(0, colours, chunk):
            members = np.flatnonzero((colour >= begin) & (colour < begin + chunk))
            cotangents = np.zeros((min(chunk, colours - begin), layout.num_pieces,
                                   COEFFICIENTS_PER_PIECE))
            np.add.at(cotangents, (colour[members] - begin, piece[members]), basis[members])
            # each (colour, joint) of a member once: its gradient row
            reads, row = np.unique(np.stack([colour[members] - begin, joint[members]]),
                                   axis=1, return_inverse=True)
            gradients = point.system.duration_gradients(
                point.coefficients, point.start, point.end, cotangents, reads[1], reads[0])
            values[members] = gradients[row.ravel()[:, None], columns[members]]
    # the explicit power of h in a physical peak, 1/h_p^m, on its own segment
    own = offsets == 0
    values[:, own] -= ((order + 1) * ratios / point.piece_durations[piece]
                       * layout.fraction[piece])[:, None]
    values *= point.durations[columns]          # by log duration
    rows = np.broadcast_to(np.arange(len(ids))[:, None], columns.shape)
    return csr_matrix((values[inside], (rows[inside], columns[inside])),
                      shape=(len(ids), segments))
