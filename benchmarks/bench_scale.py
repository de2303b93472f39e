"""Minimum time on long paths: our planner, the full SLSQP reference, TOPP-RA.

    python3 benchmarks/bench_scale.py [--sizes 50 100 200 400 1000] [--method 5555] [--joints 6]
                                      [--reference-up-to 200] [--seed 0] [--path walk]

The path of issue 11 (``--path walk``): steps N(0, 0.05) rad per joint, limits v 2-3, a
8-12, j 40-60 per joint (seed 0, or --seed). ``--path dense``: N via points evenly spaced
along straight lines through 5 random corners, as MoveIt sends a Cartesian path
(bench_dense_paths.py), under the paper's limits. Columns: our compute time, solver
iterations and Σh; the SLSQP reference (the full optimizer from the same starts,
``optimize_timing(solver=solve_slsqp)``) where N ≤ --reference-up-to, and our Σh over it
("ours" where our planner is SLSQP itself: below SLP_FROM_SEGMENTS, and for 5455/545/445);
TOPP-RA 0.6 (v + a only, 2N grid points, when installed) and our time over its time; the
largest exact peak / limit of our plan. One BLAS thread; one run per size (minutes at
N = 1000 otherwise), all in the same run so machine load is shared.
"""

from __future__ import annotations

import argparse
import logging
import time

import numpy as np

from traj5455_ros.core import Limits, peak_ratios, plan_min_time
from traj5455_ros.core.costs import make_cost
from traj5455_ros.core.methods import METHODS
from traj5455_ros.core.timing import TimingProblem, optimize_timing, single_blas_thread
from traj5455_ros.core.timing.slp import slp_applies
from traj5455_ros.core.timing.slsqp import solve_slsqp

from bench_dense_paths import LIMITS as DENSE_LIMITS, straight_line_path


def random_walk(num_points: int, joints: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    points = np.cumsum(rng.normal(0, 0.05, (num_points, joints)), axis=0)
    return points, Limits(rng.uniform(2, 3, joints), rng.uniform(8, 12, joints),
                          rng.uniform(40, 60, joints))


def toppra_seconds(points: np.ndarray, limits: Limits) -> float | None:
    try:
        import toppra
        import toppra.algorithm as algorithm
        import toppra.constraint as constraint
    except ImportError:
        return None
    logging.getLogger("toppra").setLevel(logging.ERROR)
    table = limits.per_joint(points.shape[1])
    began = time.perf_counter()
    path = toppra.SplineInterpolator(np.linspace(0, 1, len(points)), points)
    bounds = [constraint.JointVelocityConstraint(np.stack([-table[0], table[0]], axis=1)),
              constraint.JointAccelerationConstraint(np.stack([-table[1], table[1]], axis=1))]
    algorithm.TOPPRA(bounds, path, gridpoints=np.linspace(0, 1, 2 * len(points)),
                     parametrizer="ParametrizeConstAccel").compute_trajectory()
    return time.perf_counter() - began


def dense_path(num_points: int, joints: int, seed: int = 0):
    """bench_dense_paths' MoveIt-like path at ``num_points``: 5 corners (steps in ±0.5),
    the paper's limits."""
    return straight_line_path(np.random.default_rng(seed), num_points, 5, joints, 0.5), \
        DENSE_LIMITS


def timing_problem(points: np.ndarray, limits: Limits, method: str) -> TimingProblem:
    rest = np.zeros((3, points.shape[1]))
    return TimingProblem(METHODS[method], points, limits.per_joint(points.shape[1]), rest,
                         rest, make_cost("time", {}))


def reference(points: np.ndarray, limits: Limits, method: str) -> tuple[float, float]:
    problem = timing_problem(points, limits, method)
    began = time.perf_counter()
    point, _, _ = optimize_timing(problem, solver=solve_slsqp)
    return time.perf_counter() - began, point.objective


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[50, 100, 200, 400, 1000])
    parser.add_argument("--method", default="5555")
    parser.add_argument("--joints", type=int, default=6)
    parser.add_argument("--reference-up-to", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0, help="of the path")
    parser.add_argument("--path", choices=("walk", "dense"), default="walk",
                        help="the random walk, or a densely sampled straight-line path")
    args = parser.parse_args()
    print(f"{'N':>5} {'ours s':>8} {'iter':>5} {'Σh s':>9} {'ref s':>8} {'Σh/ref':>9} "
          f"{'toppra s':>9} {'ours/tp':>8} {'peak/lim':>9}")
    first = None
    with single_blas_thread():
        for size in args.sizes:
            points, limits = {"walk": random_walk, "dense": dense_path}[args.path](
                size, args.joints, args.seed)
            began = time.perf_counter()
            plan = plan_min_time(points, limits, args.method)
            ours = time.perf_counter() - began
            first = first or (size, ours)
            row = f"{size:>5} {ours:>8.2f} {plan.iterations:>5} {plan.duration:>9.3f} "
            if not slp_applies(timing_problem(points, limits, args.method)):
                row += f"{'ours':>8} {1:>9.6f} "
            elif size <= args.reference_up_to:
                seconds, objective = reference(points, limits, args.method)
                row += f"{seconds:>8.2f} {plan.duration / objective:>9.6f} "
            else:
                row += f"{'-':>8} {'-':>9} "
            topp = toppra_seconds(points, limits)
            row += (f"{topp:>9.3f} {ours / topp:>8.2f} " if topp else f"{'-':>9} {'-':>8} ")
            row += f"{peak_ratios(plan.trajectory, limits).max():>9.6f}"
            print(row, flush=True)
    print(f"\ntime(N) / time({first[0]}) follows from the 'ours s' column.")


if __name__ == "__main__":
    main()
