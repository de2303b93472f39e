"""Progress reports and abandonment of a long plan.

``plan_min_time(..., progress=callback, max_compute_time=seconds)``: the callback gets a
``Progress`` after every solver iteration and may return True to abandon the plan; past
``max_compute_time`` the plan is abandoned at the next evaluation (a few milliseconds at
planner sizes, one interpolation at any size). Both raise ``PlanningAbandoned``, a
PlanningError whose message names the field.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

from ..errors import PlanningError


class PlanningAbandoned(PlanningError):
    """The plan was abandoned: past ``max_compute_time``, or stopped by the caller."""


@dataclass(frozen=True)
class Progress:
    iteration: int          # solver iterations so far, over all starts
    objective: float        # the cost of the current iterate
    violation: float        # its largest peak / limit − 1 (≤ 0: within the limits)
    elapsed: float          # seconds since planning began


class Watch:
    """Counts iterations, reports them, and abandons past the deadline or on request."""

    def __init__(self, progress: Callable[[Progress], object] | None = None,
                 max_compute_time: float | None = None):
        self.progress = progress
        self.max_compute_time = max_compute_time
        self.began = time.perf_counter()
        self.iterations = 0

    def elapsed(self) -> float:
        return time.perf_counter() - self.began

    def check(self) -> None:
        if self.max_compute_time is not None and self.elapsed() > self.max_compute_time:
            raise PlanningAbandoned(
                f"max_compute_time: planning took longer than {self.max_compute_time:g} s "
                f"(abandoned after {self.iterations} iterations)")

    def iteration(self, objective: float, max_ratio: float) -> None:
        self.iterations += 1
        self.check()
        if self.progress is not None and self.progress(
                Progress(self.iterations, objective, max_ratio - 1, self.elapsed())) is True:
            raise PlanningAbandoned(f"progress: the caller abandoned the plan after "
                                    f"{self.iterations} iterations")
