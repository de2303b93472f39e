"""Median time of interpolate() + peaks() against a dense solve of the same system.

    python3 benchmarks/bench_interpolate.py [--repeats 30] [--methods 5455 5555]

The reference, measured in the same run, assembles the identical linear system as a
dense matrix and solves it with numpy (LAPACK gesv); it is skipped where it would take
more than a few seconds. BLAS is limited to one thread when threadpoolctl is present.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from traj5455_ros.core import interpolate
from traj5455_ros.core.assembly import System
from traj5455_ros.core.methods import get_method
from traj5455_ros.core.timing import single_blas_thread

DENSE_LIMIT = 1000


def median_seconds(call, repeats: int) -> float:
    call()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def dense_solve(method: str, positions, durations):
    layout = get_method(method).layout(len(durations))
    system = System(layout, durations)
    s = system.structure
    matrix = np.zeros((layout.num_pieces * 6,) * 2)
    matrix[s.row, s.col] = system.values
    rest = np.zeros((3, positions.shape[1]))
    return np.linalg.solve(matrix, system.rhs(positions, rest, rest))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=30)
    parser.add_argument("--methods", nargs="+", default=["5455", "5555"])
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    print(f"{'method':>7} {'N':>6} {'J':>2} {'banded+peaks ms':>16} {'dense solve ms':>15} "
          f"{'dense/banded':>12} {'µs per point':>13}")
    with single_blas_thread():
        for method in args.methods:
            for n in (10, 100, 1000, 10000):
                positions = rng.normal(size=(n, 6))
                durations = rng.uniform(0.5, 2.0, n - 1)
                banded = median_seconds(
                    lambda: interpolate(positions, durations, method).peaks(), args.repeats)
                dense = (median_seconds(lambda: dense_solve(method, positions, durations),
                                        max(3, args.repeats // 10))
                         if n <= DENSE_LIMIT else float("nan"))
                print(f"{method:>7} {n:>6} {6:>2} {banded * 1e3:>16.3f} {dense * 1e3:>15.3f} "
                      f"{dense / banded:>12.1f} {banded / n * 1e6:>13.2f}")


if __name__ == "__main__":
    main()
