"""Period jitter of the ROS-free streaming loop while a 100-point plan is computed.

A 100 Hz loop (sleep to the next deadline, then ``Planner.tick`` streams a running
motion) is timed in three cases, in one run: idle (a motion streams, nothing is
planned), a thread worker planning a 100-point request, and a process worker planning
it. Planning is mostly Python and holds the GIL, which is what a thread worker costs
the stream; a process worker pays pickling and a process instead.

    python3 benchmarks/bench_stream_jitter.py [--points 100] [--rate 100] [--seconds 4]

The planned motion streamed meanwhile is long enough to outlast the plan.

Prints, per case, the median and p99 of the period error |wake-to-wake − 1/rate| and of
the time spent in ``tick``, and the p99 period error relative to idle.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from traj5455_ros.runtime.outcome import Outcome
from traj5455_ros.runtime.parameters import PlannerParameters
from traj5455_ros.runtime.planner import Planner
from traj5455_ros.runtime.request import PointData, RequestData

JOINTS = ("x", "y", "z")
_PLANNING_CAP = 120.0      # s: a planning case lasts until planned, at most this long


def random_walk(points: int, seed: int) -> np.ndarray:
    steps = np.random.default_rng(seed).uniform(-0.05, 0.05, (points - 1, len(JOINTS)))
    return np.vstack([np.zeros(len(JOINTS)), np.cumsum(steps, axis=0)])


def request(positions: np.ndarray) -> RequestData:
    return RequestData(JOINTS, [PointData(tuple(row)) for row in positions])


def wait_planned(planner: Planner, request_id: int, clock) -> float:
    """Tick until the request's planning ends; returns its compute time."""
    while True:
        planner.tick(clock())
        for event in planner.take_events():
            if event.request_id == request_id and event.outcome in (Outcome.PLANNED,
                                                                    Outcome.REJECTED):
                return float(event.values.get("compute_time", "nan"))
        time.sleep(0.005)


def stream_loop(planner: Planner, rate: float, seconds: float, clock,
                until_planned: int | None = None) -> tuple[np.ndarray, np.ndarray, float]:
    """Wake times and tick durations of a deadline-scheduled loop; compute time of the
    awaited request (nan if none)."""
    period = 1.0 / rate
    wakes, works = [], []
    deadline = clock() + period
    compute = float("nan")
    stop_at = clock() + seconds
    while clock() < stop_at:
        pause = deadline - clock()
        if pause > 0:
            time.sleep(pause)
        wake = clock()
        planner.tick(wake)
        works.append(clock() - wake)
        wakes.append(wake)
        for event in planner.take_events():
            if event.request_id == until_planned and event.outcome is Outcome.PLANNED:
                compute = float(event.values["compute_time"])
                stop_at = min(stop_at, wake)        # planning is over: so is the case
        deadline += period
        if deadline < clock():      # late: resynchronize instead of bursting
            deadline = clock() + period
    return np.array(wakes), np.array(works), compute


def run_case(name: str, worker: str | None, arguments, clock) -> dict:
    parameters = PlannerParameters.from_values(
        {"worker": worker or "thread", "publish_rate": float(arguments.rate)})
    planner = Planner(parameters)
    try:
        # a long motion to stream (planned first, also starting the worker process)
        motion = planner.submit(request(random_walk(12, seed=1) * 20), clock())
        wait_planned(planner, motion, clock)
        awaited = None
        if worker is not None:
            awaited = planner.submit(request(random_walk(arguments.points, seed=2)), clock())
        length = arguments.seconds if awaited is None else _PLANNING_CAP
        wakes, works, compute = stream_loop(planner, arguments.rate, length, clock, awaited)
    finally:
        planner.close()
    errors = np.abs(np.diff(wakes) - 1.0 / arguments.rate)
    return {"name": name, "ticks": len(wakes), "error_median": np.median(errors),
            "error_p99": np.percentile(errors, 99), "work_median": np.median(works),
            "work_p99": np.percentile(works, 99), "compute": compute}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=100)
    parser.add_argument("--rate", type=float, default=100.0)
    parser.add_argument("--seconds", type=float, default=4.0,
                        help="length of the idle case; planning cases last until planned")
    arguments = parser.parse_args()
    clock = time.perf_counter
    cases = [run_case("idle", None, arguments, clock),
             run_case("thread worker planning", "thread", arguments, clock),
             run_case("process worker planning", "process", arguments, clock)]
    idle = cases[0]["error_p99"]
    print(f"stream loop at {arguments.rate:g} Hz, {arguments.points}-point plan "
          f"(period error = |wake-to-wake - {1e3 / arguments.rate:g} ms|)")
    print(f"{'case':26s} {'ticks':>6s} {'err median':>11s} {'err p99':>9s} {'p99/idle':>9s} "
          f"{'tick median':>12s} {'tick p99':>9s} {'plan s':>7s}")
    for case in cases:
        print(f"{case['name']:26s} {case['ticks']:6d} {case['error_median'] * 1e3:8.3f} ms "
              f"{case['error_p99'] * 1e3:6.2f} ms {case['error_p99'] / idle:9.1f} "
              f"{case['work_median'] * 1e3:9.3f} ms {case['work_p99'] * 1e3:6.2f} ms "
              f"{case['compute']:7.2f}")


if __name__ == "__main__":
    main()
