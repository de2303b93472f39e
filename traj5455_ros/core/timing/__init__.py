"""The minimum-time optimizer: ``plan_min_time`` and the pieces it is made of.

planner (public API, memory bound), model (iterate + adjoint Jacobian), banded (the
compressed sparse Jacobian), slsqp and slp (solver drivers), starts (start heuristics),
subsampled (the start for densely sampled paths), feasibility (boundary checks, scaling
onto the limits), progress (reports, abandonment), blas (one BLAS thread).
"""

from .blas import single_blas_thread
from .model import FEASIBILITY_TOLERANCE, GIVEN_TIMING_TOLERANCE, TimingPoint, TimingProblem
from .planner import TRIVIAL_SEGMENT_DURATION, Plan, PlanStatus, optimize_timing, plan_min_time
from .progress import PlanningAbandoned, Progress

__all__ = ["FEASIBILITY_TOLERANCE", "GIVEN_TIMING_TOLERANCE", "TRIVIAL_SEGMENT_DURATION",
           "Plan", "PlanStatus", "PlanningAbandoned", "Progress", "TimingPoint", "TimingProblem",
           "optimize_timing", "plan_min_time", "single_blas_thread"]
