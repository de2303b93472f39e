"""``plan_repetitive``: speed-up, a cycle repeated M times, slow-down (the paper's three phases).

1. The cycle alone: its durations and its boundary state (velocity, acceleration, jerk
   per joint), the same at its start and end, so that it repeats with continuous jerk.
2. The speed-up: from rest to the cycle's first point, arriving in that state.
3. The slow-down: from the cycle's last point, leaving in that state, to rest.
Planning costs the same whatever M; M only tiles the cycle into the final trajectory.
If the cycle's best state cannot be reached from rest (or brought back to rest) within
the limits, the cycle is re-planned with its state confined to a smaller share of the
limits (``_STATE_BOUNDS``), at worst at rest.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from numbers import Integral

import numpy as np

from .boundary import BoundaryState
from .costs import make_cost
from .errors import InfeasibleError, PlanningError
from .inputs import brief
from .interpolation import check_points
from .limits import Limits
from .methods import JERK_AT_BOTH_ENDS, get_method
from .timing import (TRIVIAL_SEGMENT_DURATION, Plan, PlanStatus, TimingPoint, TimingProblem,
                     optimize_timing, plan_min_time, single_blas_thread)
from .trajectory import Trajectory

# Junction points must coincide to this, relative to the size of the motion.
_JUNCTION_TOLERANCE = 1e-9
# The cycle's state may use this fraction of each limit. The cycle's own optimum can be
# a state the short speed-up or slow-down cannot reach or leave within the limits; the
# cycle is then re-planned with a tighter state, down to rest, which is always reachable.
_STATE_BOUNDS = (1.0, 0.5, 0.25, 0.125, 0.0625, 0.0)
# The task is returned as one trajectory holding every cycle: joining 10 000 cycles of
# config/repetitive.yaml takes about 8 s and 30 MB, 100 000 take 53 s. A larger M is a
# typo, not a shift's work between two stops.
MAX_REPETITIONS = 10_000


@dataclass(frozen=True)
class RepetitivePlan:
    """The whole task as one trajectory, and the plans of its three phases.

    ``cycle_state`` (3, J): velocity, acceleration, jerk at every cycle junction.
    """

    trajectory: Trajectory
    speed_up: Plan
    cycle: Plan
    slow_down: Plan
    repetitions: int
    cycle_state: np.ndarray
    duration: float
    compute_seconds: float


def _phase_points(value, field: str) -> np.ndarray:
    try:
        return check_points(value)
    except PlanningError as error:
        raise PlanningError(f"{field}: {error}") from None


def _check_junction(first: np.ndarray, second: np.ndarray, names: str, scale: float) -> None:
    if np.any(np.abs(first - second) > _JUNCTION_TOLERANCE * scale):
        raise PlanningError(f"{names}: must be the same via point, got {first.tolist()} "
                            f"and {second.tolist()}")


def plan_cycle(points: np.ndarray, limits: np.ndarray, method: str,
               state_bound: float = 1.0) -> tuple[Plan, np.ndarray]:
    """The minimum-time cycle through ``points`` (first = last) and its boundary state
    (3, J), each derivative within ``state_bound`` times its limit (0: at rest)."""
    clock = time.perf_counter()
    spec = get_method(method)
    rest = np.zeros((3, points.shape[1]))
    problem = TimingProblem(spec, points, limits, rest, rest, make_cost("time", {}),
                            free_cycle_state=state_bound > 0, state_bound=state_bound)
    if not np.ptp(points, axis=0).any():
        point = TimingPoint(problem, np.full(problem.num_segments, TRIVIAL_SEGMENT_DURATION))
        iterations, status = 0, PlanStatus.TRIVIAL
    else:
        point, iterations, converged = optimize_timing(problem, "cycle")
        status = PlanStatus.OPTIMAL if converged else PlanStatus.NOT_CONVERGED
    trajectory = point.trajectory()
    plan = Plan(trajectory=trajectory, durations=trajectory.durations,
                duration=trajectory.duration, iterations=iterations,
                compute_seconds=time.perf_counter() - clock, status=status, method=spec.name,
                cost="time", objective=point.objective)
    return plan, rest if point.cycle_state is None else point.cycle_state


def _join(phases: dict, limits: Limits, method: str, state: np.ndarray) -> dict:
    """Speed-up and slow-down plans into and out of the cycle state."""
    joined, plans = BoundaryState(*state), {}
    for name, start, end in (("speed_up", BoundaryState(), joined),
                             ("slow_down", joined, BoundaryState())):
        try:
            plans[name] = plan_min_time(phases[name], limits, method, start, end)
        except PlanningError as error:
            raise type(error)(f"{name} (to or from the cycle's state): {error}") from None
    return plans


def plan_repetitive(speed_up, cycle, slow_down, repetitions: int, limits: Limits,
                    method: str = "5455") -> RepetitivePlan:
    """Minimum-time task: ``speed_up`` via points from rest, ``cycle`` repeated
    ``repetitions`` times, ``slow_down`` to rest; each phase is (N, J) or (N,).

    The last point of speed_up is the cycle's first, the cycle's first and last coincide,
    and its last is slow_down's first. The result is jerk-continuous everywhere and starts
    and ends at rest with zero jerk; ``method`` must impose the jerk at both ends.
    """
    clock = time.perf_counter()
    spec = get_method(method)
    if spec.start_orders < 3 or spec.end_orders < 3:
        raise PlanningError(f"method: {spec.name!r} cannot impose the jerk at both ends, so "
                            "its cycles cannot join with continuous jerk; use one of "
                            f"{', '.join(JERK_AT_BOTH_ENDS)}")
    if isinstance(repetitions, bool) or not isinstance(repetitions, Integral) \
            or not 1 <= repetitions <= MAX_REPETITIONS:
        raise PlanningError(f"repetitions: must be a whole number from 1 to "
                            f"{MAX_REPETITIONS}, got {brief(repetitions)}")
    if not isinstance(limits, Limits):
        raise PlanningError(f"limits: must be a Limits, got {type(limits).__name__}")
    phases = {name: _phase_points(value, name) for name, value in
              (("speed_up", speed_up), ("cycle", cycle), ("slow_down", slow_down))}
    joints = {name: points.shape[1] for name, points in phases.items()}
    if len(set(joints.values())) > 1:
        raise PlanningError(f"speed_up, cycle, slow_down: must have the same number of "
                            f"joints, got {joints}")
    table = limits.per_joint(joints["cycle"])
    scale = max(1.0, max(float(np.abs(points).max()) for points in phases.values()))
    _check_junction(phases["speed_up"][-1], phases["cycle"][0],
                    "speed_up[-1], cycle[0]", scale)
    _check_junction(phases["cycle"][0], phases["cycle"][-1], "cycle[0], cycle[-1]", scale)
    _check_junction(phases["cycle"][-1], phases["slow_down"][0],
                    "cycle[-1], slow_down[0]", scale)
    for bound in _STATE_BOUNDS:
        with single_blas_thread():
            cycle_plan, state = plan_cycle(phases["cycle"], table, spec.name, bound)
        try:
            plans = _join(phases, limits, spec.name, state)
        except InfeasibleError:
            if bound == _STATE_BOUNDS[-1]:
                raise
        else:
            break
    plans["cycle"] = cycle_plan
    trajectory = Trajectory.concatenate([plans["speed_up"].trajectory]
                                        + [cycle_plan.trajectory] * repetitions
                                        + [plans["slow_down"].trajectory])
    return RepetitivePlan(trajectory=trajectory, speed_up=plans["speed_up"], cycle=cycle_plan,
                          slow_down=plans["slow_down"], repetitions=int(repetitions),
                          cycle_state=state, duration=trajectory.duration,
                          compute_seconds=time.perf_counter() - clock)
