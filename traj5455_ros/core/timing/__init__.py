"""The minimum-time optimizer: ``plan_min_time`` and the pieces it is made of.

planner (public API), model (iterate + adjoint Jacobian), slsqp and slp (solver drivers),
starts (start heuristics), feasibility (boundary checks, scaling onto the limits), blas.
"""

from .blas import single_blas_thread
from .model import FEASIBILITY_TOLERANCE, TimingPoint, TimingProblem
from .planner import TRIVIAL_SEGMENT_DURATION, Plan, optimize_timing, plan_min_time

__all__ = ["FEASIBILITY_TOLERANCE", "TRIVIAL_SEGMENT_DURATION", "Plan", "TimingPoint",
           "TimingProblem", "optimize_timing", "plan_min_time", "single_blas_thread"]
