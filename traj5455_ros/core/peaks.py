"""Exact peaks of |velocity|, |acceleration| and |jerk| over polynomial pieces.

On a piece of degree ≤ 5 the m-th derivative's extreme is at an end or at a real root
of the (m+1)-th derivative, a polynomial of degree ≤ 3: every candidate is found
directly, for all pieces and joints at once, so no peak hides between samples.
"""

from __future__ import annotations

import numpy as np

from .assembly import FALLING, W

# A leading coefficient this small next to the others moves the roots inside [0, 1]
# by about as much, which changes the value at an extreme only to second order.
_DEGENERATE = 1e-9


def derivative_polynomial(normalized: np.ndarray, order: int) -> np.ndarray:
    """Coefficients (low power first) in s of the order-th derivative, times h^order.

    ``normalized`` is (..., W) normalized coefficients; the result is (..., W - order).
    """
    return normalized[..., order:] * FALLING[order, order:]


def horner(coefficients: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Polynomials (..., K) evaluated at points (..., C) with the same leading axes: (..., C)."""
    value = np.zeros(np.broadcast_shapes(coefficients.shape[:-1] + (1,), s.shape))
    for k in range(coefficients.shape[-1] - 1, -1, -1):
        value *= s
        value += coefficients[..., k:k + 1]
    return value


def _cubic_roots(a: np.ndarray) -> np.ndarray:
    """(M, 3) real parts of the roots of (M, 4) cubics, closed form then Newton-polished.

    Viète's trigonometric form where all three are real, Cardano's elsewhere (its one
    real root repeated); two Newton steps on the original cubic remove the rounding of
    the closed forms. Much faster than batched companion-matrix eigenvalues.
    """
    b, c, d = (a[:, k] / a[:, 3] for k in (2, 1, 0))
    p = c - b * b / 3
    q = 2 * b ** 3 / 27 - b * c / 3 + d
    discriminant = (q / 2) ** 2 + (p / 3) ** 3
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.cbrt(-q / 2 - np.copysign(np.sqrt(np.maximum(discriminant, 0)), q))
        one_real = np.where(u != 0, u - p / (3 * u), 0.0)
        radius = 2 * np.sqrt(np.maximum(-p / 3, 0))
        angle = np.arccos(np.clip(3 * q / (p * radius), -1, 1)) / 3
    three_real = radius[:, None] * np.cos(angle[:, None] - 2 * np.pi / 3 * np.arange(3))
    roots = np.where((discriminant > 0)[:, None], one_real[:, None], three_real) - b[:, None] / 3
    for _ in range(2):
        value = ((roots + b[:, None]) * roots + c[:, None]) * roots + d[:, None]
        slope = (3 * roots + 2 * b[:, None]) * roots + c[:, None]
        with np.errstate(invalid="ignore", divide="ignore"):
            step = np.where(slope != 0, value / slope, 0.0)
        roots = roots - np.nan_to_num(step)
    return roots


def _roots_in_unit_interval(a: np.ndarray) -> np.ndarray:
    """(M, 3) candidate roots in [0, 1] of (M, 4) polynomials of degree ≤ 3.

    Complex roots contribute their real part and missing roots land on an end: any point
    of [0, 1] is a harmless extra candidate, since only the maximum is kept.
    """
    roots = np.empty((len(a), 3))
    c0, c1, c2 = a[:, 0], a[:, 1], a[:, 2]
    # Quadratic (and, with c2 = 0, linear) rows in the cancellation-free form:
    # q = -(c1 + sign(c1)·√disc)/2, roots q/c2 and c0/q; the vertex if they are complex.
    discriminant = c1 * c1 - 4 * c2 * c0
    q = -0.5 * (c1 + np.copysign(np.sqrt(np.abs(discriminant)), c1))
    with np.errstate(divide="ignore", invalid="ignore"):
        roots[:, 0] = np.where(discriminant >= 0, q / c2, -0.5 * c1 / c2)
        roots[:, 1] = c0 / q
    roots[:, 2] = roots[:, 0]
    cubic = np.abs(a[:, 3]) > _DEGENERATE * np.abs(a).max(axis=1)
    if cubic.any():
        roots[cubic] = _cubic_roots(a[cubic])
    np.nan_to_num(roots, copy=False, posinf=1.0, neginf=0.0)
    return np.clip(roots, 0.0, 1.0, out=roots)


def piece_peaks(normalized: np.ndarray,
                piece_durations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Peak |velocity|, |acceleration|, |jerk| per piece and joint, and where they are.

    ``normalized``: (P, W, J) coefficients in s = τ/h; returns values (3, P, J) in
    physical units and locations (3, P, J) in normalized time s ∈ [0, 1]. The three
    orders are stacked into one batch: the per-call overhead dominates at these sizes.
    """
    pieces, _, joints = normalized.shape
    by_joint = np.moveaxis(normalized, 1, 2)                      # (P, J, W)
    orders = (1, 2, 3)
    poly = np.zeros((3, pieces, joints, W - 1))
    slope = np.zeros((3, pieces, joints, W - 2))
    for k, order in enumerate(orders):
        poly[k, ..., :W - order] = derivative_polynomial(by_joint, order)
        slope[k, ..., :W - order - 1] = derivative_polynomial(by_joint, order + 1)
    batch = 3 * pieces * joints
    candidates = np.empty((batch, 5))
    candidates[:, 0] = 0.0
    candidates[:, 1] = 1.0
    candidates[:, 2:] = _roots_in_unit_interval(slope.reshape(batch, -1))
    candidates = candidates.reshape(3, pieces, joints, 5)
    values = np.abs(horner(poly, candidates))
    best = np.argmax(values, axis=-1)[..., None]
    peak = np.take_along_axis(values, best, axis=-1)[..., 0]
    location = np.take_along_axis(candidates, best, axis=-1)[..., 0]
    scale = piece_durations[None, :, None] ** np.array(orders)[:, None, None]
    return peak / scale, location
