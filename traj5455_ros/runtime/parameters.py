"""The planner node's parameters, declared once: name, type, default, range, description.

``PLANNER_PARAMETERS`` is the single source: the node declares its ROS parameters from
it, ``config/planner.yaml`` and the README's parameter table are checked against it, and
``PlannerParameters.from_values`` validates a set of values with it (at start-up and on
every ``ros2 param set``), naming the parameter in every error.

``ParameterSpec`` and ``markdown_table`` (``common.parameter_schema``) serve every node
(the gantry simulator's parameters are declared the same way). Print the README table with
``python3 -m traj5455_ros.runtime.parameters``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from ..common.joints import check_joint_names
from ..common.parameter_schema import (ParameterError, ParameterSpec, checked_values,
                                      markdown_table, one_or_per_joint)
from ..core.limits import Limits
from ..core.methods import METHODS

# Splicing a request onto a running motion imposes the running plan's velocity,
# acceleration and jerk at the start: only methods that take all three at the start
# keep the stream jerk-continuous across the switch (5455, 545, 5555, bspl5j). The
# others (the comparison methods 434, 445, spl3j) plan requests from rest only.
SPLICE_METHODS = tuple(name for name, method in METHODS.items() if method.start_orders == 3)
REST_ONLY_METHODS = tuple(name for name in METHODS if name not in SPLICE_METHODS)

# The weight options each cost of core.costs accepts (passed to plan_min_time).
COST_WEIGHTS = {"time": (), "time_jerk": ("time_weight", "jerk_weight"),
                "time_energy": ("time_weight", "energy_weight")}

WORKERS = ("thread", "process")


_LIMIT_RANGE = dict(minimum=1e-9, maximum=1e9)

PLANNER_PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec("joint_names", "string[]", ["x", "y", "z"],
                  "Joints planned for, in the order of the limits and of via_points; "
                  "requests may list them in any order", read_only=True),
    ParameterSpec("max_velocity", "double[]", [0.225],
                  "Velocity limit per joint, or one value for all (units/s)", **_LIMIT_RANGE),
    ParameterSpec("max_acceleration", "double[]", [2.4],
                  "Acceleration limit per joint, or one value for all (units/s^2)",
                  **_LIMIT_RANGE),
    ParameterSpec("max_jerk", "double[]", [2.4],
                  "Jerk limit per joint, or one value for all (units/s^3)", **_LIMIT_RANGE),
    ParameterSpec("method", "string", "5455",
                  f"Interpolation method. {', '.join(SPLICE_METHODS)} impose the start jerk, "
                  f"so a request arriving during a motion is spliced onto it; "
                  f"{', '.join(REST_ONLY_METHODS)} (comparison methods) do not: a request "
                  f"during a motion is rejected, one from rest is planned",
                  choices=tuple(METHODS)),
    ParameterSpec("cost", "string", "time",
                  "Cost of the timing optimization: time, time + jerk_weight * integral of "
                  "jerk^2, or time + energy_weight * integral of acceleration^2",
                  choices=tuple(COST_WEIGHTS)),
    ParameterSpec("time_weight", "double", 1.0,
                  "Weight of the total time in the time_jerk and time_energy costs",
                  minimum=1e-9, maximum=1e9),
    ParameterSpec("jerk_weight", "double", 1.0,
                  "Weight of the jerk integral in the time_jerk cost", minimum=0.0,
                  maximum=1e9),
    ParameterSpec("energy_weight", "double", 1.0,
                  "Weight of the acceleration integral in the time_energy cost", minimum=0.0,
                  maximum=1e9),
    ParameterSpec("publish_rate", "double", 100.0,
                  "Rate of ~/joint_trajectory while a motion runs, and sampling rate of "
                  "~/planned_trajectory (Hz)", minimum=1.0, maximum=1000.0, read_only=True),
    ParameterSpec("window_size", "integer", 10,
                  "Points ahead per ~/joint_trajectory message, on the grid of "
                  "1/publish_rate steps, after the point at its stamp: a late message "
                  "still leaves points ahead (10 at 100 Hz outlast the ~20 ms p99 tick "
                  "lateness measured during planning on 2 cores)",
                  minimum=1, maximum=1000),
    ParameterSpec("feedback_topic", "string", "joint_states",
                  "sensor_msgs/JointState topic with the measured positions",
                  read_only=True),
    ParameterSpec("start_tolerance", "double", 0.001,
                  "A request whose first point is farther than this from the start state "
                  "gets the start state prepended as its first via point (units)",
                  minimum=0.0, maximum=1e9),
    ParameterSpec("max_tracking_error", "double", 0.05,
                  "Measured position farther than this from the plan stops the motion "
                  "smoothly and aborts the request (units)", minimum=1e-9, maximum=1e9),
    ParameterSpec("feedback_timeout", "double", 0.5,
                  "Feedback older than this counts as absent: no tracking check, and an idle "
                  "start from the last command or the request's first point (s)",
                  minimum=1e-3, maximum=3600.0),
    ParameterSpec("worker", "string", "process",
                  "Where plans are computed: a separate process keeps the stream's timing "
                  "(the GIL), and a cancel, a newer request or max_compute_time terminates "
                  "a running plan there (a warm spare process takes over at once); a "
                  "thread cannot be killed: its plan runs on, unused, up to max_compute_time",
                  choices=WORKERS, read_only=True),
    ParameterSpec("max_via_points", "integer", 1000,
                  "Requests with more via points are rejected on arrival", minimum=2,
                  maximum=1000000),
    ParameterSpec("max_duration", "double", 600.0,
                  "Motions longer than this are rejected: on arrival when the via points "
                  "at max_velocity or the given time_from_start already take longer, "
                  "else when planned (s)", minimum=1e-3, maximum=1e7),
    ParameterSpec("max_planned_trajectory_points", "integer", 100000,
                  "Plans whose ~/planned_trajectory (sampled at publish_rate) would hold "
                  "more points are rejected, on arrival when a lower bound of the "
                  "duration already says so", minimum=2, maximum=10000000),
    # 30 s, not 10: 81-point Cartesian paths of the 3-axis gantry took a median 6.5 s and
    # up to 12.5 s on a 2-core machine (bench_dense_paths.py --points 81 81 --joints 3 3
    # --paths 6). With the process worker a cancel or a newer request stops a plan at once,
    # so the bound only says how long a hopeless request may hold the worker.
    ParameterSpec("max_compute_time", "double", 30.0,
                  "A plan still computing after this long is abandoned and its request "
                  "rejected (s)", minimum=1e-3, maximum=3600.0),
    ParameterSpec("goal_timing", "string", "retime",
                  "What a ~/follow_joint_trajectory goal's time_from_start means: retime (the "
                  "positions are via points, planned for minimum time) or keep (the given "
                  "timing, checked against the limits)", choices=("retime", "keep")),
    ParameterSpec("path_position_tolerance", "double", 0.0,
                  "Default path position tolerance of a ~/follow_joint_trajectory goal (0: "
                  "not checked; a goal's own tolerances override it) (units)",
                  minimum=0.0, maximum=1e9),
    ParameterSpec("goal_position_tolerance", "double", 0.0,
                  "Default goal position tolerance of a ~/follow_joint_trajectory goal (0: "
                  "not checked) (units)", minimum=0.0, maximum=1e9),
    ParameterSpec("goal_time_tolerance", "double", 1.0,
                  "Default time after the planned end for a ~/follow_joint_trajectory goal "
                  "to get within its goal tolerance (s)", minimum=0.0, maximum=3600.0),
    ParameterSpec("cycle_speed_up", "double[]", [],
                  "Speed-up via points of the ~/run_cycle task, from rest to the cycle's "
                  "first point, row-major N x J in joint_names order", minimum=-1e9,
                  maximum=1e9),
    ParameterSpec("cycle_points", "double[]", [],
                  "Cycle via points of the ~/run_cycle task (first = last), row-major N x J",
                  minimum=-1e9, maximum=1e9),
    ParameterSpec("cycle_slow_down", "double[]", [],
                  "Slow-down via points of the ~/run_cycle task, from the cycle's last point "
                  "to rest, row-major N x J", minimum=-1e9, maximum=1e9),
    ParameterSpec("cycle_repetitions", "integer", 1,
                  "How often the ~/run_cycle task runs its cycle (0: until cancelled)",
                  minimum=0, maximum=1000000),
    ParameterSpec("via_points", "double[]", [],
                  "Via points for the ~/plan service, row-major N x J in joint_names order "
                  "(empty: ~/plan has nothing to plan)", minimum=-1e9, maximum=1e9),
)

SPECS: dict[str, ParameterSpec] = {spec.name: spec for spec in PLANNER_PARAMETERS}


@dataclass(frozen=True)
class PlannerParameters:
    """Validated values of every planner parameter (arrays as tuples)."""

    joint_names: tuple[str, ...]
    max_velocity: tuple[float, ...]
    max_acceleration: tuple[float, ...]
    max_jerk: tuple[float, ...]
    method: str
    cost: str
    time_weight: float
    jerk_weight: float
    energy_weight: float
    publish_rate: float
    window_size: int
    feedback_topic: str
    start_tolerance: float
    max_tracking_error: float
    feedback_timeout: float
    worker: str
    max_via_points: int
    max_duration: float
    max_planned_trajectory_points: int
    max_compute_time: float
    goal_timing: str
    path_position_tolerance: float
    goal_position_tolerance: float
    goal_time_tolerance: float
    cycle_speed_up: tuple[float, ...]
    cycle_points: tuple[float, ...]
    cycle_slow_down: tuple[float, ...]
    cycle_repetitions: int
    via_points: tuple[float, ...]

    @classmethod
    def from_values(cls, values: Mapping[str, object] | None = None) -> "PlannerParameters":
        """Defaults overridden by ``values``; ParameterError naming what is wrong."""
        parameters = cls(**checked_values(SPECS, values, "planner"))
        parameters._check_joints()
        return parameters

    def replace(self, values: Mapping[str, object]) -> "PlannerParameters":
        """These parameters with some changed, validated as a whole."""
        current = {name: getattr(self, name) for name in SPECS}
        current.update(values)
        return PlannerParameters.from_values(current)

    def _check_joints(self) -> None:
        check_joint_names(self.joint_names)
        joints = len(self.joint_names)
        for name in ("max_velocity", "max_acceleration", "max_jerk"):
            if len(getattr(self, name)) not in (1, joints):
                raise ParameterError(
                    f"{name}: need one value or {joints} (one per joint), "
                    f"got {len(getattr(self, name))}")
        for name in ("via_points", "cycle_speed_up", "cycle_points", "cycle_slow_down"):
            if len(getattr(self, name)) % joints:
                raise ParameterError(
                    f"{name}: {len(getattr(self, name))} values are not rows of {joints} "
                    f"(one per joint in joint_names)")

    @property
    def num_joints(self) -> int:
        return len(self.joint_names)

    @property
    def limits(self) -> Limits:
        return Limits(one_or_per_joint(self.max_velocity),
                      one_or_per_joint(self.max_acceleration), one_or_per_joint(self.max_jerk))

    @property
    def limit_table(self) -> np.ndarray:
        """(3, J) velocity, acceleration and jerk limits."""
        return self.limits.per_joint(self.num_joints)

    @property
    def period(self) -> float:
        return 1.0 / self.publish_rate

    @property
    def cost_options(self) -> dict[str, float]:
        """The weights ``plan_min_time`` takes for ``cost``."""
        return {name: getattr(self, name) for name in COST_WEIGHTS[self.cost]}

    @property
    def via_point_rows(self) -> np.ndarray:
        """(N, J) the via_points parameter as rows."""
        return np.array(self.via_points, dtype=float).reshape(-1, self.num_joints)


if __name__ == "__main__":
    print(markdown_table(PLANNER_PARAMETERS))
