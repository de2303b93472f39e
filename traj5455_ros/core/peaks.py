"""Exact peaks of |velocity|, |acceleration| and |jerk| over polynomial pieces.

On a piece of degree ≤ 5 the m-th derivative's extreme is at an end or at a real root
of the (m+1)-th derivative: linear for the jerk, quadratic for the acceleration, cubic
for the velocity. Every candidate is found in closed form, for all pieces and joints at
once, so no peak hides between samples.
"""

from __future__ import annotations

import numpy as np

from .assembly import COEFFICIENTS_PER_PIECE, FALLING

# A leading coefficient this small next to the others moves the roots inside [0, 1]
# by about as much, which changes the value at an extreme only to second order.
_DEGENERATE = 1e-9
# Candidates this close (in normalized time) to the peak are the peak itself.
_SAME_POINT = 1e-6
ORDERS = (1, 2, 3)
_THIRDS_OF_A_TURN = 2 * np.pi / 3 * np.arange(3)[:, None]


def derivative_polynomial(normalized: np.ndarray, order: int) -> np.ndarray:
    """Coefficients (low power first) in s of the order-th derivative, times h^order.

    ``normalized`` is (..., 6) normalized coefficients; the result is (..., 6 - order).
    """
    return normalized[..., order:] * FALLING[order, order:]


def _quadratic_roots(c0, c1, c2, out: np.ndarray) -> None:
    """Both roots of c0 + c1 s + c2 s² into ``out`` (2, M), cancellation-free; also linear.

    q = -(c1 + sign(c1)·√disc)/2 gives q/c2 and c0/q; with c2 = 0 the second is the
    linear root. Complex pairs give the vertex. Infinities and NaNs are left for the
    caller, which clips every candidate into [0, 1] (any point there is harmless).
    """
    discriminant = c1 * c1 - 4 * c2 * c0
    q = -0.5 * (c1 + np.copysign(np.sqrt(np.abs(discriminant)), c1))
    np.divide(np.where(discriminant >= 0, q, -0.5 * c1), c2, out=out[0])
    np.divide(c0, q, out=out[1])


def _cubic_roots(c0, c1, c2, c3) -> np.ndarray:
    """(3, M) real parts of the roots of cubics, closed form then Newton-polished.

    Viète's trigonometric form where all three are real, Cardano's elsewhere (its one
    real root repeated); two Newton steps on the cubic remove the closed forms'
    rounding. Much faster than batched companion-matrix eigenvalues. Each column gets
    only its own form: the transcendental functions cost more than the rest together.
    Call under ``np.errstate`` that ignores division and invalid values.
    """
    b, c, d = c2 / c3, c1 / c3, c0 / c3
    p = c - b * b / 3
    q = 2 * b ** 3 / 27 - b * c / 3 + d
    discriminant = (q / 2) ** 2 + (p / 3) ** 3
    roots = np.empty((3, len(b)))
    one = discriminant > 0
    if one.any():
        p1, q1 = p[one], q[one]
        u = np.cbrt(-q1 / 2 - np.copysign(np.sqrt(discriminant[one]), q1))
        roots[:, one] = np.where(u != 0, u - p1 / (3 * u), 0.0)
    three = ~one
    if three.any():
        p3 = p[three]
        radius = 2 * np.sqrt(np.maximum(-p3 / 3, 0))
        # fmax/fmin, not clip: a triple root (p = q = 0) gives 0/0, which must become a
        # finite angle for radius 0 to place all three roots on it
        angle = np.arccos(np.fmin(np.fmax(3 * q[three] / (p3 * radius), -1.0), 1.0)) / 3
        roots[:, three] = radius * np.cos(angle - _THIRDS_OF_A_TURN)
    roots -= b / 3
    for _ in range(2):
        value = ((roots + b) * roots + c) * roots + d
        slope = (3 * roots + 2 * b) * roots + c
        step = value / slope
        roots = np.where(np.isfinite(step), roots - step, roots)
    return roots


def candidate_extremes(normalized: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points of [0, 1] that include every extreme of each derivative, and |derivative|
    there, each (5, 3·P·J): columns are (order, piece, joint), rows the two ends, then
    the real roots of the next derivative (real parts of complex ones, harmless).

    Every order in one array: the planner calls this at every iterate, where the
    number of numpy calls, not the arithmetic, dominates.
    """
    pieces, _, joints = normalized.shape
    columns = pieces * joints
    # coefficient-major (6, P·J): each coefficient one contiguous row
    rows = np.ascontiguousarray(normalized.transpose(1, 0, 2)).reshape(
        COEFFICIENTS_PER_PIECE, columns)
    # (5, 3, P·J) coefficients of each order's polynomial, low power first, zero-padded
    poly = np.zeros((COEFFICIENTS_PER_PIECE - 1, len(ORDERS), columns))
    for k, order in enumerate(ORDERS):
        np.multiply(rows[order:], FALLING[order, order:, None],
                    out=poly[:COEFFICIENTS_PER_PIECE - order, k])
    poly = poly.reshape(COEFFICIENTS_PER_PIECE - 1, -1)
    slope = poly[1:] * np.arange(1, COEFFICIENTS_PER_PIECE - 1)[:, None]
    points = np.empty((5, poly.shape[1]))
    points[0], points[1] = 0.0, 1.0
    roots = points[2:]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        _quadratic_roots(*slope[:3], out=roots)
        roots[2] = roots[0]
        # only the velocity's slope (the first block of columns) can be a cubic
        velocity = slope[:, :columns]
        cubic = np.abs(velocity[3]) > _DEGENERATE * np.abs(velocity).max(axis=0)
        if cubic.any():
            roots[:, :columns][:, cubic] = _cubic_roots(*velocity[:, cubic])
        # fmax drops NaN (to 0) and clips -inf, fmin clips +inf: every candidate in [0, 1]
        np.fmin(np.fmax(roots, 0.0, out=roots), 1.0, out=roots)
    values = np.empty_like(points)
    values[0] = poly[0]
    # Horner over all other candidates at once (at s = 1 too: the value it gives
    # there is the one the peaks have always had, to the last bit)
    others = values[1:]
    others[:] = poly[-1]
    for coefficient in poly[-2::-1]:
        others *= points[1:]
        others += coefficient
    return points, np.abs(values, out=values)


def _physical(values: np.ndarray, piece_durations: np.ndarray) -> np.ndarray:
    """(3, P, J) peaks in physical units from their normalized values (3·P·J,)."""
    values = values.reshape(len(ORDERS), len(piece_durations), -1)
    # A piece so short that h^order underflows, or the peak over it overflows, has an
    # unbounded peak unless it is still: inf (never NaN, which would compare as within any
    # limit). One so long that h^order overflows has none: 0.
    with np.errstate(over="ignore"):
        scale = piece_durations[None, :, None] ** np.array(ORDERS)[:, None, None]
        peaks = np.divide(values, scale, out=np.full(values.shape, np.inf), where=scale > 0)
    peaks[values == 0] = 0.0
    return peaks


def peak_values(normalized: np.ndarray, piece_durations: np.ndarray) -> np.ndarray:
    """Peak |velocity|, |acceleration|, |jerk| per piece and joint, (3, P, J), in
    physical units, for ``normalized`` (P, 6, J) coefficients in s = τ/h."""
    return _physical(candidate_extremes(normalized)[1].max(axis=0), piece_durations)


def piece_peaks(candidates: tuple[np.ndarray, np.ndarray],
                piece_durations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``peak_values`` and where the peaks are: normalized time s ∈ [0, 1], (3, P, J),
    from the ``candidate_extremes`` of the normalized coefficients."""
    points, values = candidates
    # argmax along the short axis costs more than the rest together on long
    # trajectories: peak_values serves callers that need no locations
    best = np.argmax(values, axis=0)
    every = np.arange(values.shape[1])
    return (_physical(values[best, every], piece_durations),
            points[best, every].reshape(len(ORDERS), len(piece_durations), -1))


def runner_up_peaks(candidates: tuple[np.ndarray, np.ndarray],
                    piece_durations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The largest |derivative| at a candidate other than the peak's (further than
    _SAME_POINT from it), in physical units, and where it is: each (3, P, J); 0 where the
    peak is the only extreme. ``candidates``: as for ``piece_peaks``.

    A peak is the larger of its extremes, so where two are nearly equal (a jerk at a
    piece's end and inside it) a step moves it from one to the other, and its gradient
    describes only the one it is at now.
    """
    points, values = candidates
    every = np.arange(values.shape[1])
    peak = points[np.argmax(values, axis=0), every]
    others = np.where(np.abs(points - peak) > _SAME_POINT, values, 0.0)
    second = np.argmax(others, axis=0)
    return (_physical(others[second, every], piece_durations),
            points[second, every].reshape(len(ORDERS), len(piece_durations), -1))
