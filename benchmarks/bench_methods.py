"""Minimum-time execution and compute time of each method on the same via points.

    python3 benchmarks/bench_methods.py [--quick] [--methods 5455 545 5555 spl3j bspl5j]

Random sequences (fixed seed, via points uniform in a ±0.2 m box per axis) for
N ∈ {8, 15, 30, 60} and J ∈ {3, 6}, plus the shipped demo cases, all under the paper's
limits (0.225 m/s, 2.4 m/s², 2.4 m/s³ per axis). Prints Σh and the planner's compute
time per method, and the ratios that decide when to prefer 5555 over 5455 (5555 ÷ 5455)
and what jerk continuity costs over a cubic spline (5555 ÷ spl3j).
"""

from __future__ import annotations

import argparse

import numpy as np

from traj5455_ros.cases.case_file import load_case_file
from traj5455_ros.core import Limits
from traj5455_ros.core.timing import plan_min_time
from traj5455_ros.share import config_file

PAPER_LIMITS = Limits(velocity=0.225, acceleration=2.4, jerk=2.4)
DEFAULT_METHODS = ["5455", "545", "5555", "spl3j", "bspl5j"]


def cases(quick: bool):
    rng = np.random.default_rng(5455)
    sizes = (8, 15) if quick else (8, 15, 30, 60)
    for joints in (3, 6):
        for n in sizes:
            yield f"random {n}x{joints}", rng.uniform(-0.2, 0.2, (n, joints)), PAPER_LIMITS
    for name in ("pick_and_place.yaml", "circle.yaml"):
        case = load_case_file(config_file(name))
        yield case.name, case.positions, case.limits


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="only N = 8 and 15")
    parser.add_argument("--methods", nargs="+", default=DEFAULT_METHODS)
    args = parser.parse_args()
    header = "".join(f"{m + ' s':>12}{'ms':>8}" for m in args.methods)
    print(f"{'case':<22}{header}{'5555/5455':>11}{'5555/spl3j':>11}")
    for name, positions, limits in cases(args.quick):
        totals, row = {}, ""
        for method in args.methods:
            plan = plan_min_time(positions, limits, method)
            totals[method] = plan.duration
            row += f"{plan.duration:>12.3f}{plan.compute_seconds * 1e3:>8.0f}"
        ratios = "".join(f"{totals[a] / totals[b]:>11.3f}" if {a, b} <= totals.keys()
                         else f"{'':>11}" for a, b in (("5555", "5455"), ("5555", "spl3j")))
        print(f"{name:<22}{row}{ratios}", flush=True)


if __name__ == "__main__":
    main()
