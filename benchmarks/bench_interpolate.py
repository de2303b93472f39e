"""Median time of interpolate() + peaks() against scipy's compiled quintic spline fit.

    python3 benchmarks/bench_interpolate.py [--repeats 30] [--methods 5455 5555]

The reference, measured in the same run on the same via points and times, is
``scipy.interpolate.make_interp_spline(k=5)`` (an interpolating quintic B-spline fitted by
compiled code; it computes no peaks). Issue 11 asks for ours ≤ 3 × it at 1000 × 6. BLAS is
limited to one thread when threadpoolctl is present, as in planning.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.interpolate import make_interp_spline

from traj5455_ros.core import interpolate
from traj5455_ros.core.timing import single_blas_thread

JOINTS = 6


def median_seconds(call, repeats: int) -> float:
    call()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=30)
    parser.add_argument("--methods", nargs="+", default=["5455", "5555"])
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    print(f"{'method':>7} {'N':>6} {'J':>2} {'ours ms':>9} {'spline k=5 ms':>14} "
          f"{'ours/spline':>11} {'µs per point':>13}")
    with single_blas_thread():
        for method in args.methods:
            for n in (10, 100, 1000, 10000):
                positions = rng.normal(size=(n, JOINTS))
                durations = rng.uniform(0.5, 2.0, n - 1)
                times = np.concatenate([[0.0], np.cumsum(durations)])
                repeats = max(5, args.repeats // (1 + n // 2000))
                ours = median_seconds(
                    lambda: interpolate(positions, durations, method).peaks(), repeats)
                spline = median_seconds(lambda: make_interp_spline(times, positions, k=5),
                                        repeats)
                print(f"{method:>7} {n:>6} {JOINTS:>2} {ours * 1e3:>9.3f} {spline * 1e3:>14.3f} "
                      f"{ours / spline:>11.2f} {ours / n * 1e6:>13.2f}")


if __name__ == "__main__":
    main()
