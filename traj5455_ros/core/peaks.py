"""Exact peaks of |velocity|, |acceleration| and |jerk| over polynomial pieces.

On a piece of degree ≤ 5 the m-th derivative's extreme is at an end or at a real root
of the (m+1)-th derivative, a polynomial of degree ≤ 3: every candidate is found in
closed form, for all pieces and joints at once, so no peak hides between samples.
"""

from __future__ import annotations

import numpy as np

from .assembly import COEFFICIENTS_PER_PIECE, FALLING

# A leading coefficient this small next to the others moves the roots inside [0, 1]
# by about as much, which changes the value at an extreme only to second order.
_DEGENERATE = 1e-9
ORDERS = (1, 2, 3)
_BLOCK = 4096   # columns per pass of piece_peaks


def derivative_polynomial(normalized: np.ndarray, order: int) -> np.ndarray:
    """Coefficients (low power first) in s of the order-th derivative, times h^order.

    ``normalized`` is (..., 6) normalized coefficients; the result is (..., 6 - order).
    """
    return normalized[..., order:] * FALLING[order, order:]


def _quadratic_roots(c0, c1, c2) -> tuple[np.ndarray, np.ndarray]:
    """Both roots of c0 + c1 s + c2 s² in the cancellation-free form; also linear rows.

    q = -(c1 + sign(c1)·√disc)/2 gives q/c2 and c0/q; with c2 = 0 the second is the
    linear root. Complex pairs give the vertex. Infinities and NaNs are left for the
    caller, which clips every candidate into [0, 1] (any point there is harmless).
    """
    discriminant = c1 * c1 - 4 * c2 * c0
    q = -0.5 * (c1 + np.copysign(np.sqrt(np.abs(discriminant)), c1))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(discriminant >= 0, q / c2, -0.5 * c1 / c2), c0 / q


def _cubic_roots(c0, c1, c2, c3) -> np.ndarray:
    """(3, M) real parts of the roots of cubics, closed form then Newton-polished.

    Viète's trigonometric form where all three are real, Cardano's elsewhere (its one
    real root repeated); two Newton steps on the cubic remove the closed forms'
    rounding. Much faster than batched companion-matrix eigenvalues.
    """
    b, c, d = c2 / c3, c1 / c3, c0 / c3
    p = c - b * b / 3
    q = 2 * b ** 3 / 27 - b * c / 3 + d
    discriminant = (q / 2) ** 2 + (p / 3) ** 3
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.cbrt(-q / 2 - np.copysign(np.sqrt(np.maximum(discriminant, 0)), q))
        one_real = np.where(u != 0, u - p / (3 * u), 0.0)
        radius = 2 * np.sqrt(np.maximum(-p / 3, 0))
        angle = np.arccos(np.clip(3 * q / (p * radius), -1, 1)) / 3
    three_real = radius * np.cos(angle - 2 * np.pi / 3 * np.arange(3)[:, None])
    roots = np.where(discriminant > 0, one_real, three_real) - b / 3
    for _ in range(2):
        value = ((roots + b) * roots + c) * roots + d
        slope = (3 * roots + 2 * b) * roots + c
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            step = value / slope
        roots = np.where(np.isfinite(step), roots - step, roots)
    return roots


def _candidates(slope: np.ndarray) -> np.ndarray:
    """(5, M) points of [0, 1] that include every extreme of a polynomial on it.

    ``slope`` is (K ≤ 4, M): the coefficients of the polynomial's derivative. The ends,
    then the real roots of the derivative (real parts of complex ones, harmless).
    """
    m = slope.shape[1]
    padded = np.zeros((4, m))
    padded[:len(slope)] = slope
    c0, c1, c2, c3 = padded
    points = np.empty((5, m))
    points[0], points[1] = 0.0, 1.0
    points[2], points[3] = _quadratic_roots(c0, c1, c2)
    points[4] = points[2]
    cubic = np.abs(c3) > _DEGENERATE * np.abs(padded).max(axis=0)
    if cubic.any():
        points[2:, cubic] = _cubic_roots(c0[cubic], c1[cubic], c2[cubic], c3[cubic])
    # fmax drops NaN (to 0) and clips -inf, fmin clips +inf: every candidate in [0, 1]
    return np.fmin(np.fmax(points, 0.0, out=points), 1.0, out=points)


def piece_peaks(normalized: np.ndarray,
                piece_durations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Peak |velocity|, |acceleration|, |jerk| per piece and joint, and where they are.

    ``normalized``: (P, 6, J) coefficients in s = τ/h; returns values (3, P, J) in
    physical units and locations (3, P, J) in normalized time s ∈ [0, 1].
    """
    pieces, _, joints = normalized.shape
    columns = pieces * joints
    # Coefficient-major (K, 3·P·J): each coefficient a contiguous row and the three
    # orders side by side, so one pass of array operations serves all of them (the
    # planner calls this at every iterate, where per-call overhead dominates).
    rows = np.ascontiguousarray(np.moveaxis(normalized, 1, 0)).reshape(
        COEFFICIENTS_PER_PIECE, -1)
    poly = np.zeros((COEFFICIENTS_PER_PIECE - 1, len(ORDERS) * columns))
    for k, order in enumerate(ORDERS):
        poly[:COEFFICIENTS_PER_PIECE - order, k * columns:(k + 1) * columns] = (
            rows[order:] * FALLING[order, order:, None])
    slope = poly[1:] * np.arange(1, COEFFICIENTS_PER_PIECE - 1)[:, None]
    values = np.empty(poly.shape[1])
    locations = np.empty(poly.shape[1])
    # in blocks that stay in cache: the arithmetic is memory-bound on long trajectories
    for block in range(0, poly.shape[1], _BLOCK):
        part = slice(block, block + _BLOCK)
        points = _candidates(slope[:, part])
        at_points = np.zeros_like(points)
        for coefficient in poly[::-1, part]:      # Horner over all candidates at once
            at_points *= points
            at_points += coefficient
        np.abs(at_points, out=at_points)
        best = np.argmax(at_points, axis=0)
        every = np.arange(points.shape[1])
        values[part] = at_points[best, every]
        locations[part] = points[best, every]
    shape = (len(ORDERS), pieces, joints)
    scale = piece_durations[None, :, None] ** np.array(ORDERS)[:, None, None]
    # A piece so short that h^order underflows has an unbounded peak unless it is still:
    # inf (never NaN, which would compare as within any limit).
    peaks = np.divide(values.reshape(shape), scale, out=np.full(shape, np.inf),
                      where=scale > 0)
    peaks[values.reshape(shape) == 0] = 0.0
    return peaks, locations.reshape(shape)
