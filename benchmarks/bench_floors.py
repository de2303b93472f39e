"""What one step of our planner costs, against the whole of what issue 11 compares it with.

    python3 benchmarks/bench_floors.py [--repeats 20]

Goals 1, 3 and 4 of issue 11 ask for no more compute than TOPP-RA on a 1000 × 6 random walk,
half of TOPP-RA's on paper-size cases, and interpolate + peaks within 3 × scipy's compiled
``make_interp_spline(k=5)`` at 1000 × 6. Each row below is a step that a plan (or an
interpolation) takes at least once, timed alone at the plan's optimum: where one step already
costs what a goal allows for the whole, fewer iterations cannot reach the goal. Medians over
--repeats, all in one run; one BLAS thread.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.interpolate import make_interp_spline
from scipy.linalg import lapack

from traj5455_ros.core import Limits, interpolate, plan_min_time
from traj5455_ros.core.assembly import System
from traj5455_ros.core.peaks import candidate_extremes
from traj5455_ros.core.timing import TimingPoint, single_blas_thread, slp

from bench_interpolate import median_seconds
from bench_plan import LIMITS as PAPER_LIMITS, available, paper_like_cases, toppra_plan
from bench_scale import random_walk, timing_problem, toppra_seconds

# SLP's trust region near the optimum of the 1000-point walk (it settles at 0.006-0.025)
_RADIUS = 0.0125


def median_ms(call, repeats: int) -> float:
    return 1e3 * median_seconds(call, repeats)


def row(goal: str, what: str, ms: float | None, allowed: float | None) -> None:
    """``ms`` None: not measured (TOPP-RA not installed)."""
    value = f"{ms:>10.3f}" if ms is not None else f"{'-':>10}"
    share = f"{ms / allowed:>9.2f}" if ms is not None and allowed else f"{'-':>9}"
    print(f"{goal:>4}  {what:<62} {value} {share}")


def long_path(repeats: int) -> None:
    points, limits = random_walk(1000, 6)
    topp = toppra_seconds(points, limits)
    allowed = 1e3 * topp if topp else None
    row("1", "TOPP-RA v + a, whole plan: the goal for ours", allowed, allowed)
    began = time.perf_counter()
    plan = plan_min_time(points, limits, "5555")
    row("1", f"ours (5555), whole plan: {plan.iterations} SLP iterations",
        1e3 * (time.perf_counter() - began), allowed)
    problem = timing_problem(points, limits, "5555")
    point = TimingPoint(problem, plan.durations)
    row("1", "one evaluation: interpolate, exact peaks, runner-ups",
        median_ms(lambda: TimingPoint(problem, plan.durations).runner_ups, repeats), allowed)
    reach = np.exp(slp._REACH * np.repeat(slp.ORDERS, point.ratios[0].size) * _RADIUS)
    ids = np.flatnonzero(point.ratios.ravel() * reach >= 1)
    rivals = np.flatnonzero(point.runner_ups[0].ravel() * reach >= 1)
    box = np.full(problem.num_segments, _RADIUS)
    lp_rows = slp._linearized_rows(point, ids, rivals, slp.BAND, box)[0].shape[0]
    row("1", f"one LP step: banded Jacobian and HiGHS ({lp_rows} rows)",
        median_ms(lambda: slp._lp_step(point, ids, rivals, slp.BAND, box, plan.duration),
                  max(3, repeats // 4)), allowed)


def paper_size(repeats: int) -> None:
    points = paper_like_cases()["pick&place"]
    limits = Limits(*PAPER_LIMITS)
    topp = median_ms(lambda: toppra_plan(points), repeats) if available("toppra") else None
    allowed = topp / 2 if topp else None
    row("3", "pick & place 8 × 3: TOPP-RA, whole plan", topp, allowed)
    row("3", "  half of it: the goal for ours", allowed, allowed)
    plan = plan_min_time(points, limits)
    row("3", f"ours (5455), whole plan: {plan.iterations} SLSQP iterations",
        median_ms(lambda: plan_min_time(points, limits), repeats), allowed)
    problem = timing_problem(points, limits, "5455")
    every = np.arange(TimingPoint(problem, plan.durations).ratios.size)

    def evaluation():
        point = TimingPoint(problem, plan.durations)
        problem.constraint_jacobian(point, every)

    row("3", "one evaluation: interpolate, exact peaks, their Jacobian",
        median_ms(evaluation, 10 * repeats), allowed)


def interpolation(repeats: int) -> None:
    rng = np.random.default_rng(0)
    points = rng.normal(size=(1000, 6))
    durations = rng.uniform(0.5, 2.0, 999)
    times = np.concatenate([[0.0], np.cumsum(durations)])
    spline = median_ms(lambda: make_interp_spline(times, points, k=5), repeats)
    allowed = 3 * spline
    row("4", "1000 × 6: make_interp_spline(k=5)", spline, allowed)
    row("4", "  3 × it: the goal for ours", allowed, allowed)
    trajectory = interpolate(points, durations, "5555")
    row("4", "ours (5555): interpolate + peaks",
        median_ms(lambda: interpolate(points, durations, "5555").peaks(), repeats), allowed)
    layout, rest = trajectory.layout, np.zeros((3, 6))
    row("4", "  its system: assembly, banded LU, solve (6 unknowns a piece)",
        median_ms(lambda: System(layout, durations).solve(points, rest, rest), repeats),
        allowed)
    row("4", "  exact peak candidates of its 3 × 999 × 6 polynomials",
        median_ms(lambda: candidate_extremes(trajectory.normalized), repeats), allowed)
    # the reduced system of docs/method.md §3: velocity and acceleration at each via point,
    # 2 unknowns per knot coupled to both neighbours (bandwidths 3); diagonally dominant
    lower = upper = 3
    unknowns = 2 * len(points)
    band = rng.uniform(-1, 1, (2 * lower + upper + 1, unknowns))
    band[lower + upper] += 2 * (lower + upper)
    rhs = rng.normal(size=(unknowns, points.shape[1]))
    row("4", "  LAPACK banded LU and solve alone of a reduced (v, a) system",
        median_ms(lambda: lapack.dgbsv(lower, upper, band, rhs), repeats), allowed)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=20)
    args = parser.parse_args()
    print(f"{'goal':>4}  {'step':<62} {'ms':>10} {'÷ allowed':>9}")
    with single_blas_thread():
        long_path(args.repeats)
        paper_size(args.repeats)
        interpolation(args.repeats)


if __name__ == "__main__":
    main()
