"""How much a plan through a densely sampled straight-line path moves when its via points
move by 1e-12 (relative): the planner's sensitivity on MoveIt-like input.

    python3 benchmarks/bench_dense_paths.py [--paths 60] [--seed 7] [--every-constraint]
                                            [--points 15 60] [--joints 2 6]

Each path runs through 3-6 random corners (steps uniform in ±0.15 m, 2-6 joints) and is
sampled at 15-60 evenly spaced via points, as a Cartesian path arrives from MoveIt; the
method is 5455, 5555 or 545 at random, under the paper's limits. Each is planned as given
and with every position moved by a relative 1e-12 (far below any robot's resolution).
Prints how many plans did not converge, the distribution of Σh(moved) / Σh(given) (a
planner whose result does not depend on rounding would print 1 everywhere), and the
geometric mean of Σh, the total compute over all plans and its median and largest per
plan (to compare two checkouts:
``PYTHONPATH=<checkout> python3 benchmarks/bench_dense_paths.py``). With
``--every-constraint``, each path as given is also planned by SLSQP seeing every peak
constraint (no ``_ConstraintSlots``, slower), and Σh(planned) / Σh(every constraint) is
printed: what the slots cost in plan quality.
"""

from __future__ import annotations

import argparse
from unittest import mock

import numpy as np

from traj5455_ros.core import Limits, PlanStatus, plan_min_time
from traj5455_ros.core.timing import single_blas_thread, slsqp

LIMITS = Limits(0.225, 2.4, 2.4)


def straight_line_path(rng: np.random.Generator, count: int, corners: int, joints: int,
                       step: float = 0.15) -> np.ndarray:
    """(count, joints) via points evenly spaced along straight lines through ``corners``
    random corners (steps uniform in ±``step``)."""
    path = np.cumsum(rng.uniform(-step, step, (corners, joints)), axis=0)
    where = np.linspace(0, corners - 1, count)
    return np.stack([np.interp(where, np.arange(corners), column) for column in path.T],
                    axis=1)


def dense_path(rng: np.random.Generator, points: tuple[int, int] = (15, 60),
               joints: tuple[int, int] = (2, 6)) -> tuple[np.ndarray, str]:
    """Via points, at least and at most ``points`` of them through ``joints`` joints, and a
    method."""
    corners, num_joints = int(rng.integers(3, 7)), int(rng.integers(joints[0], joints[1] + 1))
    count = int(rng.integers(points[0], points[1] + 1))
    method = ("5455", "5555", "545")[int(rng.integers(3))]
    return straight_line_path(rng, count, corners, num_joints), method


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--paths", type=int, default=60)
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--every-constraint", action="store_true",
                        help="also plan with SLSQP seeing every constraint")
    parser.add_argument("--points", type=int, nargs=2, default=(15, 60), metavar=("LOW", "HIGH"))
    parser.add_argument("--joints", type=int, nargs=2, default=(2, 6), metavar=("LOW", "HIGH"))
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    ratios, unconverged, durations, compute, against_every = [], 0, [], [], []
    with single_blas_thread():
        for _ in range(args.paths):
            points, method = dense_path(rng, args.points, args.joints)
            given = plan_min_time(points, LIMITS, method)
            moved = plan_min_time(points * (1 + 1e-12), LIMITS, method)
            unconverged += sum(plan.status is PlanStatus.NOT_CONVERGED for plan in (given, moved))
            durations += [given.duration, moved.duration]
            compute += [given.compute_seconds, moved.compute_seconds]
            ratios.append(moved.duration / given.duration)
            if args.every_constraint:
                with mock.patch.object(slsqp, "_MIN_SLOTS", np.iinfo(int).max):
                    every = plan_min_time(points, LIMITS, method)
                against_every.append(given.duration / every.duration)
    ratios = np.array(ratios)
    print(f"{args.paths} paths, {2 * args.paths} plans, {unconverged} not converged")
    print(f"Σh(moved) / Σh(given): min {ratios.min():.3f}  p10 {np.quantile(ratios, 0.1):.3f}  "
          f"median {np.median(ratios):.4f}  p90 {np.quantile(ratios, 0.9):.3f}  "
          f"max {ratios.max():.3f};  {(np.abs(ratios - 1) > 0.01).sum()} move by more than 1 %")
    print(f"geometric mean Σh {np.exp(np.mean(np.log(durations))):.4f} s; compute "
          f"{sum(compute):.1f} s in all, per plan median {np.median(compute):.2f} s, "
          f"max {max(compute):.2f} s")
    if against_every:
        against_every = np.array(against_every)
        print(f"Σh(given) / Σh(every constraint): geometric mean "
              f"{np.exp(np.mean(np.log(against_every))):.4f}  p90 "
              f"{np.quantile(against_every, 0.9):.3f}  max {against_every.max():.3f}")


if __name__ == "__main__":
    main()
