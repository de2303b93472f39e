"""The one exception family of the core: every message names the field and the problem."""


class PlanningError(ValueError):
    """Input that cannot be interpolated or planned (bad shape, value, or method)."""


class InfeasibleError(PlanningError):
    """Well-formed input for which no timing satisfies the limits."""
