"""Minimum-time planning by size: compute time, Σh, binding limits; TOPP-RA and Ruckig beside it.

    python3 benchmarks/bench_plan.py [--quick] [--method 5455] [--seed 0]

Cases: two paper-like 3-axis tasks (pick and place, 8 via points; circle in a tilted
plane, 7 via points) and random via points in a ±0.2 m box, N = 4 … 200, J = 3 and 6,
all with the paper's limits (0.225 m/s, 2.4 m/s², 2.4 m/s³ per axis).

Columns: median planning time over the repeats, SLSQP iterations, Σh, how many
(piece, joint) peaks bind per quantity (v/a/j), and the planning time in units of one
interpolate() + peaks() of the result (measured in the same run, so machine load cancels).
When installed (``pip install toppra ruckig``), the same via points and limits go to
  - TOPP-RA: time-optimal along a cubic spline through the via points, velocity and
    acceleration only (its spline parametrization); its peak jerk and any limit it exceeds
    are reported (velocity/acceleration sampled densely, jerk exact: piecewise constant);
  - Ruckig (community version): state to state, stopping at every via point, jerk-limited.
    Intermediate positions are never passed (that Ruckig feature calls a cloud service).
Ratios: T/T_x is our execution time over theirs, ms/ms_x our planning time over theirs.
BLAS is limited to one thread when threadpoolctl is present.
"""

from __future__ import annotations

import argparse
import logging
import time

import numpy as np

from traj5455_ros.core import Limits, interpolate, plan_min_time
from traj5455_ros.core.timing import single_blas_thread

LIMITS = (0.225, 2.4, 2.4)
BINDING = 1 - 1e-6


def paper_like_cases() -> dict[str, np.ndarray]:
    above, lift = np.array([0.0, 0.0, 0.05]), np.array([0.0, 0.0, 0.05])
    pick, place = np.zeros(3), np.array([0.2, 0.1, 0.0])
    pick_and_place = np.array([pick + above, pick, pick + lift, [0.1, 0.05, 0.09],
                               place + lift, place, place + lift, [0.1, 0.05, 0.09]])
    angles = np.linspace(0, 2 * np.pi, 7)
    tilt = np.deg2rad(30)
    circle = 0.1 * np.stack([np.cos(angles), np.sin(angles) * np.cos(tilt),
                             np.sin(angles) * np.sin(tilt)], axis=1)
    return {"pick&place": pick_and_place, "circle": circle}


def median_seconds(call, repeats: int) -> tuple[float, object]:
    result = call()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        result = call()
        times.append(time.perf_counter() - start)
    return float(np.median(times)), result


def repeats_for(num_points: int, quick: bool) -> int:
    if quick:
        return 3 if num_points <= 50 else 1
    return 7 if num_points <= 25 else 5 if num_points <= 50 else 3


def toppra_plan(points: np.ndarray):
    """(duration, peak ratios (3, J) v/a/j) of TOPP-RA along a chord-length cubic spline."""
    import toppra
    import toppra.algorithm as algorithm
    import toppra.constraint as constraint

    logging.getLogger("toppra").setLevel(logging.ERROR)
    joints = points.shape[1]
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    path = toppra.SplineInterpolator(chord / chord[-1], points, bc_type="clamped")
    limits = [constraint.JointVelocityConstraint(np.tile([-LIMITS[0], LIMITS[0]], (joints, 1))),
              constraint.JointAccelerationConstraint(np.tile([-LIMITS[1], LIMITS[1]],
                                                             (joints, 1)))]
    trajectory = algorithm.TOPPRA(limits, path, parametrizer="ParametrizeSpline"
                                  ).compute_trajectory(0, 0)
    return trajectory


def toppra_peaks(trajectory) -> np.ndarray:
    spline = trajectory.cspl
    times = np.union1d(np.linspace(0, trajectory.duration, 20001), spline.x)
    velocity = np.abs(spline(times, 1)).max(axis=0)
    acceleration = np.abs(spline(times, 2)).max(axis=0)
    jerk = np.abs(spline.c[0]).max(axis=0) * 6          # cubic pieces: constant jerk
    return np.stack([velocity, acceleration, jerk]) / np.array(LIMITS)[:, None]


def ruckig_plan(points: np.ndarray) -> float:
    """Total duration of Ruckig rest-to-rest motions between consecutive via points."""
    import ruckig

    joints = points.shape[1]
    generator = ruckig.Ruckig(joints)
    total = 0.0
    for here, there in zip(points[:-1], points[1:]):
        request = ruckig.InputParameter(joints)
        request.current_position, request.target_position = here.tolist(), there.tolist()
        request.current_velocity = request.current_acceleration = [0.0] * joints
        request.target_velocity = request.target_acceleration = [0.0] * joints
        request.max_velocity = [LIMITS[0]] * joints
        request.max_acceleration = [LIMITS[1]] * joints
        request.max_jerk = [LIMITS[2]] * joints
        trajectory = ruckig.Trajectory(joints)
        if generator.calculate(request, trajectory) not in (ruckig.Result.Working,
                                                            ruckig.Result.Finished):
            raise RuntimeError("ruckig failed")
        total += trajectory.duration
    return total


def available(module: str) -> bool:
    try:
        __import__(module)
    except ImportError:
        return False
    return True


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer sizes and repeats")
    parser.add_argument("--method", default="5455")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    cases = [(name, points) for name, points in paper_like_cases().items()]
    sizes = (4, 8, 12, 25, 50) if args.quick else (4, 8, 12, 25, 50, 100, 200)
    cases += [("random", rng.uniform(-0.2, 0.2, (n, joints)))
              for joints in (3, 6) for n in sizes]
    limits = Limits(*LIMITS)
    have_toppra, have_ruckig = available("toppra"), available("ruckig")
    print(f"method {args.method}; toppra: {'yes' if have_toppra else 'not installed'}; "
          f"ruckig: {'yes' if have_ruckig else 'not installed'}")
    header = (f"{'case':>10} {'N':>4} {'J':>2} {'plan ms':>9} {'iter':>5} {'Σh s':>8} "
              f"{'binding v/a/j':>13} {'×interp':>8} |"
              f"{'toppra ms':>10} {'ms/ms_tp':>8} {'T_tp s':>7} {'T/T_tp':>7} {'jerk/lim':>9} "
              f"{'v,a/lim':>11} |"
              f"{'ruckig ms':>10} {'T_rk s':>7} {'T/T_rk':>7}")
    print(header)
    print("-" * len(header))
    with single_blas_thread():
        for name, points in cases:
            num_points, joints = points.shape
            repeats = repeats_for(num_points, args.quick)
            seconds, plan = median_seconds(
                lambda: plan_min_time(points, limits, args.method), repeats)
            ratios = plan.trajectory.piece_peaks / np.array(LIMITS)[:, None, None]
            binding = "/".join(str(int(n)) for n in (ratios >= BINDING).sum(axis=(1, 2)))
            one_interpolation, _ = median_seconds(
                lambda: interpolate(points, plan.durations, args.method).peaks(), 20)
            row = (f"{name:>10} {num_points:>4} {joints:>2} {seconds * 1e3:>9.2f} "
                   f"{plan.iterations:>5} {plan.duration:>8.3f} {binding:>13} "
                   f"{seconds / one_interpolation:>8.0f} |")
            if have_toppra:
                toppra_seconds, trajectory = median_seconds(lambda: toppra_plan(points),
                                                            repeats)
                peaks = toppra_peaks(trajectory)
                row += (f"{toppra_seconds * 1e3:>10.2f} {seconds / toppra_seconds:>8.2f} "
                        f"{trajectory.duration:>7.3f} "
                        f"{plan.duration / trajectory.duration:>7.2f} "
                        f"{peaks[2].max():>9.2f} "
                        f"{peaks[0].max():>5.3f},{peaks[1].max():>5.3f} |")
            else:
                row += f"{'-':>10} {'-':>8} {'-':>7} {'-':>7} {'-':>9} {'-':>11} |"
            if have_ruckig:
                ruckig_seconds, duration = median_seconds(lambda: ruckig_plan(points), repeats)
                row += (f"{ruckig_seconds * 1e3:>10.2f} {duration:>7.3f} "
                        f"{plan.duration / duration:>7.2f}")
            else:
                row += f"{'-':>10} {'-':>7} {'-':>7}"
            print(row, flush=True)
    print("\nbinding v/a/j: (piece, joint) peaks within 1e-6 of the velocity / acceleration / "
          "jerk limit at the optimum. jerk/lim and v,a/lim: TOPP-RA's peak over the limit "
          "(> 1: exceeded; it bounds jerk not at all, v and a only on its grid).")


if __name__ == "__main__":
    main()
