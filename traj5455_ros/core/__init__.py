"""The ROS-free core: interpolants, exact peaks, planning. Imports neither rclpy nor messages."""

from .boundary import BoundaryState
from .errors import InfeasibleError, InputError, PlanningError, Traj5455Error
from .interpolation import interpolate
from .limits import Limits, peak_ratios
from .methods import METHODS
from .metrics import TrajectoryMetrics, trajectory_metrics
from .timing import Plan, PlanStatus, PlanningAbandoned, Progress, plan_min_time
from .repetitive import RepetitivePlan, plan_repetitive
from .trajectory import Peaks, Trajectory

__all__ = ["BoundaryState", "InfeasibleError", "InputError", "Limits", "peak_ratios", "METHODS",
           "Peaks", "PlanningError",
           "Trajectory", "interpolate", "TrajectoryMetrics", "trajectory_metrics",
           "Plan", "PlanStatus", "PlanningAbandoned", "Progress", "plan_min_time", "RepetitivePlan",
           "plan_repetitive", "Traj5455Error"]
