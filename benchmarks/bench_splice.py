"""How often a request arriving during a motion is spliced on directly, and at what cost.

A running minimum-time plan (the splice tests' 5-point path, paper limits) is cut at
random times; each request is planned as the runtime does it (``splice.start_state``
on a timeline, ``splice.planning_job``, ``job.run_job``), in two kinds:

  - resend: the running plan's remaining via points. A direct splice certainly exists
    (the running plan's own remaining timing); it must be found, and be no slower.
  - random: 1-3 via points uniform in the path's bounding box, the runtime engineer's
    scan. Many of these have no direct timing at all: the joint would have to reverse
    or stop short from its current velocity, acceleration and jerk ("via stop").

Each kind runs with the warm start the runtime passes (the running plan's remaining
timing when the segment counts match) and without it (the core's own starts only).

    python3 benchmarks/bench_splice.py [--requests 75] [--seed 0]

Columns: direct / via stop / rejected counts; for resend, how many direct plans are no
slower than the running plan's remainder (relative 1e-6); median and p90 planning time,
and the median planning time in units of planning the same via points from rest
(measured in the same run, so machine load cancels). BLAS is limited to one thread when
threadpoolctl is present.
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

from traj5455_ros.core import BoundaryState, plan_min_time
from traj5455_ros.core.timing import single_blas_thread
from traj5455_ros.runtime.job import DIRECT, VIA_STOP, run_job
from traj5455_ros.runtime.parameters import PlannerParameters
from traj5455_ros.runtime.request import Request
from traj5455_ros.runtime.splice import planning_job, start_state
from traj5455_ros.runtime.timeline import Segment, Timeline

PATH = np.array([[0.0, 0.0, 0.0], [0.1, 0.05, 0.1], [0.25, 0.15, 0.2], [0.45, 0.27, 0.2],
                 [0.7, 0.42, 0.0]])
NO_SLOWER = 1 + 1e-6


def requests(kind: str, running, count: int, rng: np.random.Generator):
    """(splice time, via points (n, 3)) pairs of one kind."""
    for _ in range(count):
        t = float(rng.uniform(0, running.duration))
        if kind == "resend":
            yield t, PATH[np.searchsorted(running.breakpoints, t, side="right"):]
        else:
            yield t, rng.uniform(PATH.min(axis=0), PATH.max(axis=0),
                                 (int(rng.integers(1, 4)), 3))


def scan(kind: str, warm: bool, running, parameters: PlannerParameters, count: int,
         seed: int) -> str:
    timeline = Timeline(parameters.num_joints)
    timeline.splice(0.0, [Segment(running, 0.0, 1)])
    outcomes = {DIRECT: 0, VIA_STOP: 0, "rejected": 0}
    no_slower, seconds, relative = 0, [], []
    for index, (t, points) in enumerate(requests(kind, running, count,
                                                 np.random.default_rng(seed))):
        request = Request(points, None, None, BoundaryState())
        start = start_state(timeline, None, request, now=t, lead=0.0)
        job = planning_job(index, request, start, parameters)
        if not warm:
            job = dataclasses.replace(job, initial_durations=None)
        result = run_job(job)
        seconds.append(result.compute_seconds)
        clock = time.perf_counter()
        plan_min_time(job.positions, parameters.limits)          # the same points from rest
        relative.append(result.compute_seconds / (time.perf_counter() - clock))
        if result.motion is None:
            outcomes["rejected"] += 1
            continue
        outcomes[result.motion.splice] += 1
        remainder = running.duration - t
        if kind == "resend" and result.motion.splice == DIRECT \
                and result.motion.duration <= remainder * NO_SLOWER:
            no_slower += 1
    slower = f"{no_slower:>10}" if kind == "resend" else f"{'-':>10}"
    return (f"{kind:>7} {'yes' if warm else 'no':>5} {count:>5} {outcomes[DIRECT]:>7} "
            f"{outcomes[VIA_STOP]:>9} {outcomes['rejected']:>9} {slower} "
            f"{np.median(seconds) * 1e3:>8.1f} {np.percentile(seconds, 90) * 1e3:>8.1f} "
            f"{np.median(relative):>7.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--requests", type=int, default=75, help="requests per kind")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    parameters = PlannerParameters.from_values({"worker": "thread"})
    with single_blas_thread():
        running = plan_min_time(PATH, parameters.limits).trajectory
        header = (f"{'kind':>7} {'warm':>5} {'reqs':>5} {'direct':>7} {'via stop':>9} "
                  f"{'rejected':>9} {'no slower':>10} {'med ms':>8} {'p90 ms':>8} "
                  f"{'×rest':>7}")
        print(f"running plan: {len(PATH)} via points, {running.duration:.3f} s")
        print(header)
        print("-" * len(header))
        for kind in ("resend", "random"):
            for warm in (True, False):
                print(scan(kind, warm, running, parameters, args.requests, args.seed),
                      flush=True)
    print("\nno slower: direct plans within 1e-6 of the running plan's remainder (resend "
          "only). ×rest: median planning time over that of the same via points from rest.")


if __name__ == "__main__":
    main()
