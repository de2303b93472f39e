"""Costs of a timing: total time, plus optional integrals of squared jerk or acceleration.

The integrals are exact: on a piece of duration h with normalized coefficients ĉ
(``s = τ/h``), the m-th derivative is f_m(s) / h^m with f_m a polynomial in s, so

    ∫_0^h (q^(m))² dτ = ĉᵀ Q_m ĉ / h^(2m-1),   Q_m[i, k] = F[m,i] F[m,k] / (i + k - 2m + 1)

(F the falling factorials), summed over pieces and joints. A cost gives its partial
derivatives in ĉ and in h; the planner chains them through d ĉ / d h.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assembly import COEFFICIENTS_PER_PIECE, FALLING
from .errors import PlanningError
from .inputs import as_float_array

COSTS = ("time", "time_jerk", "time_energy")

# cost name -> (derivative order of the integrand, name of its weight option)
_INTEGRANDS = {"time_jerk": (3, "jerk_weight"), "time_energy": (2, "energy_weight")}


def _gram(order: int) -> np.ndarray:
    """Q_m (6, 6): ∫_0^1 f_m(s)² ds = ĉᵀ Q_m ĉ for the m-th derivative."""
    i = np.arange(COEFFICIENTS_PER_PIECE)
    power = i[:, None] + i[None, :] - 2 * order + 1        # of s in the integrand, plus one
    below = (i[:, None] < order) | (i[None, :] < order)    # terms the derivative removes
    return np.where(below, 0.0, np.outer(FALLING[order], FALLING[order])
                    / np.where(below, 1, power))


_GRAMS = {order: _gram(order) for order, _ in _INTEGRANDS.values()}


@dataclass(frozen=True)
class Cost:
    """``time_weight · Σh + weight · ∫‖q^(order)‖² dt``; order 0 means time only."""

    name: str
    time_weight: float = 1.0
    weight: float = 0.0
    order: int = 0

    def integral(self, normalized: np.ndarray, piece_durations: np.ndarray) -> np.ndarray:
        """(P, J) ∫ (q^(order))² over each piece and joint; normalized is (P, 6, J)."""
        quadratic = np.einsum("pij,ik,pkj->pj", normalized, _GRAMS[self.order], normalized)
        return quadratic / piece_durations[:, None] ** (2 * self.order - 1)

    def value(self, normalized: np.ndarray, piece_durations: np.ndarray) -> float:
        total = self.time_weight * float(np.sum(piece_durations))
        if self.order:
            total += self.weight * float(np.sum(self.integral(normalized, piece_durations)))
        return total

    def coefficient_gradient(self, normalized: np.ndarray,
                             piece_durations: np.ndarray) -> np.ndarray | None:
        """∂ cost / ∂ ĉ at fixed durations, (P, 6, J); None for time alone."""
        if not self.order:
            return None
        weighted = np.einsum("ik,pkj->pij", _GRAMS[self.order], normalized)
        return 2 * self.weight * weighted / piece_durations[:, None, None] ** (2 * self.order - 1)

    def piece_gradient(self, normalized: np.ndarray, piece_durations: np.ndarray) -> np.ndarray:
        """∂ cost / ∂ piece durations at fixed ĉ, (P,)."""
        gradient = np.full(len(piece_durations), self.time_weight)
        if self.order:
            gradient -= self.weight * (2 * self.order - 1) * self.integral(
                normalized, piece_durations).sum(axis=1) / piece_durations
        return gradient


def make_cost(name: str, options: dict) -> Cost:
    """The cost called ``name`` with its options; PlanningError naming what is wrong."""
    if name not in COSTS:
        raise PlanningError(f"cost: unknown cost {name!r}; choose one of {', '.join(COSTS)}")
    allowed = ("time_weight", _INTEGRANDS[name][1]) if name in _INTEGRANDS else ()
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        raise PlanningError(f"cost_options: {unknown[0]!r} is not an option of cost {name!r} "
                            f"(it accepts: {', '.join(allowed) or 'none'})")
    if name == "time":
        return Cost(name)
    weights = {}
    for option in allowed:
        value = as_float_array(options.get(option, 1.0), f"cost_options.{option}")
        if value.ndim != 0 or value < 0:
            raise PlanningError(f"cost_options.{option}: must be one number ≥ 0, got {value}")
        weights[option] = float(value)
    if weights["time_weight"] <= 0:
        # without a price on time every integral keeps falling as the motion slows down
        raise PlanningError("cost_options.time_weight: must be positive, got "
                            f"{weights['time_weight']:g}")
    order, option = _INTEGRANDS[name]
    return Cost(name, weights["time_weight"], weights[option], order)
