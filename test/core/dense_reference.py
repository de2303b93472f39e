"""Independent reference: a brute-force dense solve in raw monomial coefficients.

Written from the method document, not from the package: each segment k is
q_k(τ) = Σ_i c_{k,i} τ^i in local time τ ∈ [0, h_k], one unknown per coefficient, and
every condition (positions, continuity, boundary values) is one dense row.
"""

from math import factorial

import numpy as np

# (segment degrees, continuity order at each interior via point, start orders, end orders)
PATTERNS = {
    "5455": lambda s: ([5] + [4] * (s - 3) + [5, 5], [3] * (s - 1), 3, 3),
    "545": lambda s: ([5] + [4] * (s - 2) + [5], [3] * (s - 1), 3, 2),
    "5555": lambda s: ([5] * s, [3] + [4] * (s - 3) + [3], 3, 3),
    "445": lambda s: ([4] * (s - 1) + [5], [3] * (s - 1), 2, 2),
    "434": lambda s: ([4] + [3] * (s - 2) + [4], [2] * (s - 1), 2, 2),
}


def derivative_row(degree: int, order: int, tau: float) -> np.ndarray:
    """d^order/dτ^order of τ^i at τ, for i = 0..degree."""
    return np.array([factorial(i) / factorial(i - order) * tau ** (i - order) if i >= order
                     else 0.0 for i in range(degree + 1)])


def dense_solve(method, positions, durations, start, end):
    """Coefficient lists (one (deg+1, J) array per segment) of the method's trajectory.

    positions (N, J); durations (N-1,); start/end (3, J) velocity, acceleration, jerk.
    """
    s = len(durations)
    degrees, continuity, start_orders, end_orders = PATTERNS[method](s)
    offsets = np.concatenate([[0], np.cumsum(np.array(degrees) + 1)])
    n = offsets[-1]
    rows, rhs = [], []

    def condition(parts, value):
        row = np.zeros(n)
        for segment, coefficients in parts:
            row[offsets[segment]:offsets[segment + 1]] += coefficients
        rows.append(row)
        rhs.append(value)

    zero = np.zeros(positions.shape[1])
    for k in range(s):
        condition([(k, derivative_row(degrees[k], 0, 0.0))], positions[k])
        condition([(k, derivative_row(degrees[k], 0, durations[k]))], positions[k + 1])
    for k in range(s - 1):
        for m in range(1, continuity[k] + 1):
            condition([(k, derivative_row(degrees[k], m, durations[k])),
                       (k + 1, -derivative_row(degrees[k + 1], m, 0.0))], zero)
    for m in range(1, start_orders + 1):
        condition([(0, derivative_row(degrees[0], m, 0.0))], start[m - 1])
    for m in range(1, end_orders + 1):
        condition([(s - 1, derivative_row(degrees[-1], m, durations[-1]))], end[m - 1])
    solution = np.linalg.solve(np.array(rows), np.array(rhs))
    return [solution[offsets[k]:offsets[k + 1]] for k in range(s)]


def evaluate(coefficients, durations, t, order):
    """Reference values (len(t), J) of the order-th derivative at global times t."""
    breakpoints = np.concatenate([[0.0], np.cumsum(durations)])
    segment = np.clip(np.searchsorted(breakpoints, t, side="right") - 1, 0, len(durations) - 1)
    out = []
    for time, k in zip(t, segment):
        row = derivative_row(len(coefficients[k]) - 1, order, time - breakpoints[k])
        out.append(row @ coefficients[k])
    return np.array(out)
