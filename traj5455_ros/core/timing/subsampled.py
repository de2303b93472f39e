"""A start for densely sampled paths: plan every k-th via point, then place every via point
at the time that plan passes it.

A Cartesian path from MoveIt arrives as hundreds of via points along a smooth curve. Its
optimal timing encodes a smooth speed along the curve, and the feasible timings are a
thin sliver around it: a 1 % random change of an optimal timing needed up to twice the
time to fit the limits again. From the chord start (equal durations for equal steps) SLP
gained a fraction of a per cent per iteration and stopped 1.4-1.8x above SLSQP's optimum
(bench_scale.py --path dense). A plan of at most COARSE_SEGMENTS segments through a
subsample of the via points has the speed profile of the whole path; read along the arc
length it gives every via point its time.
"""

from __future__ import annotations

import numpy as np

from .feasibility import scaled_onto_limits
from .model import TimingPoint, TimingProblem

# Segments of the subsample at most: on 12 random dense paths of 151-400 points (5555,
# bspl5j) the geometric mean Σh was 9.35 s with 80, 10.77 with 60, 9.46 with 100.
COARSE_SEGMENTS = 80
# A path counts as densely sampled when the median cosine between consecutive steps (in
# units of each joint's velocity limit) is above this: straight or gently curving.
# Random walks have a median near 0, a sampled straight line 1 but at its corners.
_SMOOTH_TURN = 0.9
# Samples of the coarse plan per via point, to read its arc length.
_SAMPLES_PER_POINT = 20


def densely_sampled(problem: TimingProblem) -> bool:
    """More via points than COARSE_SEGMENTS + 1 along a path that turns gently."""
    return problem.num_segments > COARSE_SEGMENTS and turns_gently(problem)


def turns_gently(problem: TimingProblem) -> bool:
    """Whether the path turns gently from each step to the next, as one sampled along
    lines or smooth curves does (and a random walk does not)."""
    steps = _scaled_steps(problem.points, problem.limits)
    lengths = np.linalg.norm(steps, axis=1)
    if len(steps) < 2 or not np.all(lengths > 0):
        return False
    cosines = np.einsum("ij,ij->i", steps[:-1], steps[1:]) / (lengths[:-1] * lengths[1:])
    return bool(np.median(cosines) > _SMOOTH_TURN)


def _scaled_steps(points: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """Steps from each point to the next, in units of each joint's velocity limit."""
    return np.diff(points, axis=0) / limits[0]


def _arc_length(points: np.ndarray, limits: np.ndarray) -> np.ndarray:
    lengths = np.linalg.norm(_scaled_steps(points, limits), axis=1)
    return np.concatenate([[0.0], np.cumsum(lengths)])


def subsampled_start(problem: TimingProblem, optimize) -> TimingPoint | None:
    """From rest: the timing read off the plan of a subsample (every k-th via point and the
    last), scaled onto the limits, or None when two via points would share a time.
    ``optimize`` plans the subsample (``planner.optimize_timing`` with a solver)."""
    points = problem.points
    stride = -(-problem.num_segments // COARSE_SEGMENTS)
    kept = np.unique(np.append(np.arange(0, len(points), stride), len(points) - 1))
    coarse = TimingProblem(problem.method, points[kept], problem.limits, problem.start,
                           problem.end, problem.cost, watch=problem.watch)
    trajectory = optimize(coarse)[0].trajectory()
    times = np.linspace(0.0, trajectory.duration, _SAMPLES_PER_POINT * len(points))
    travelled = _arc_length(trajectory.evaluate(times), problem.limits)
    along = _arc_length(points, problem.limits)
    durations = np.diff(np.interp(along * (travelled[-1] / along[-1]), travelled, times))
    return scaled_onto_limits(TimingPoint(problem, durations)) if np.all(durations > 0) \
        else None
