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
from scipy.ndimage import gaussian_filter1d, maximum_filter1d

from .feasibility import scaled_onto_limits, segment_time_factors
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
# Rounds of slowing the read-off timing down around its excesses (see _slowed_at_excesses).
_SLOWING_ROUNDS = 4
# Beyond 3 x COARSE_SEGMENTS the subsample cuts corners by more strides than SLP wins back
# (5555 and bspl5j at 1000 points, 4 seeds: 15.2-16.3 s, where 6 of the 8 plans from every
# third via point took 12.9-14.7 s); there every third via point is planned too, itself
# through these starts, and the faster start is taken: over 300-1000 points, Σh 0.942x
# on geometric mean (0.80 to 1.0: never longer), for 1.65x the compute (up to 3.1 s a
# plan at 1000 points).
_REFINED_STRIDE = 3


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
    last), slowed down where it exceeds the limits and scaled onto them; or None when two
    via points would share a time. ``optimize`` plans a subsample
    (``planner._plan_subsample``).

    The subsample has at most COARSE_SEGMENTS segments; where that takes a stride above
    _REFINED_STRIDE, every _REFINED_STRIDE-th via point is planned as well (a dense path
    of its own, so through this same start in turn), and the faster start is taken.
    """
    strides = [-(-problem.num_segments // COARSE_SEGMENTS)]
    if strides[0] > _REFINED_STRIDE:
        strides.append(_REFINED_STRIDE)
    starts = [start for start in (_read_off(problem, optimize, stride) for stride in strides)
              if start is not None]
    return min(starts, key=lambda point: point.objective, default=None)


def _read_off(problem: TimingProblem, optimize, stride: int) -> TimingPoint | None:
    points = problem.points
    kept = np.unique(np.append(np.arange(0, len(points), stride), len(points) - 1))
    coarse = TimingProblem(problem.method, points[kept], problem.limits, problem.start,
                           problem.end, problem.cost, watch=problem.watch)
    trajectory = optimize(coarse)[0].trajectory()
    times = np.linspace(0.0, trajectory.duration, _SAMPLES_PER_POINT * len(points))
    travelled = _arc_length(trajectory.evaluate(times), problem.limits)
    along = _arc_length(points, problem.limits)
    durations = np.diff(np.interp(along * (travelled[-1] / along[-1]), travelled, times))
    return _slowed_at_excesses(TimingPoint(problem, durations), stride) \
        if np.all(durations > 0) else None


def _slowed_at_excesses(point: TimingPoint, stride: int) -> TimingPoint | None:
    """The read-off timing slowed down only where it exceeds the limits, scaled onto them.

    The subsample cuts each corner of the path over about one stride, and read off its
    plan the whole path passes its sharper corners too fast: on a 151-point path up to
    6.8x the jerk limit there and on the limits elsewhere, so scaled uniformly onto them
    it took 1.9x as long as its plan. Each round stretches the segments by their time
    factors (``segment_time_factors``), each spread over a stride to either side: a
    timing that is not smooth along the path has peaks of its own (a random 1 % change
    needed up to twice the time), a factor for each segment alone diverged, and spreads
    of half a stride or of two gave plans 2-7 % longer (geometric mean, 5555 and bspl5j
    at 151-400 points, 4 seeds). Of the rounds scaled onto the limits, the fastest.
    """
    best = scaled_onto_limits(point)
    for _ in range(_SLOWING_ROUNDS):
        excess = np.log(np.maximum(segment_time_factors(point), 1.0))
        spread = gaussian_filter1d(maximum_filter1d(excess, 2 * stride + 1, mode="nearest"),
                                   stride, mode="nearest")
        point = TimingPoint(point.problem, point.durations * np.exp(spread))
        scaled = scaled_onto_limits(point)
        if scaled is not None and (best is None or scaled.objective < best.objective):
            best = scaled
    return best
