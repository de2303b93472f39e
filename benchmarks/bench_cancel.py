"""How fast the ROS-free planner frees its process worker: cancel, supersede, abandon, close.

A 100 Hz loop (``Planner.tick`` on the wall clock, in its own thread, as the node's
stream timer) runs throughout. In one run, each repeated ``--repeats`` times:

* reference: a short request (pick & place, 8 points) planned on an idle worker;
* cancel: a long request (``--points`` via points, minutes of planning) is cancelled
  1 s into its plan, and the short request sent at once: the time from the cancel to
  the short request's "planned", against the reference;
* supersede: the short request sent 1 s into a long plan (no cancel);
* burst: ``BURST`` short requests back to back on a ready worker: the time to the last
  one's "planned" (each newer request stops the running plan only once the spare
  process is ready, not by killing and respawning a process per request);
* max_compute_time: a long plan with max_compute_time 1 s: the time from its start to
  its rejection, and to the short request's "planned" sent right then;
* close: ``Planner.close()`` 1 s into a long plan.

    python3 benchmarks/bench_cancel.py [--points 2000] [--repeats 3]

Prints medians (s) and ratios to the reference, and the stream's tick lateness (p50,
p99, max, ms) idle and while the cases ran.
"""

from __future__ import annotations

import argparse
import threading
import time

import numpy as np

from traj5455_ros.runtime.outcome import Outcome
from traj5455_ros.runtime.parameters import PlannerParameters
from traj5455_ros.runtime.planner import Planner
from traj5455_ros.runtime.request import PointData, RequestData
from traj5455_ros.share import config_file

JOINTS = ("x", "y", "z")
_WARM_UP = 8.0      # s for both planner processes to import numpy and scipy
BURST = 40          # requests in the burst case (the node test's burst)


def random_walk(points: int) -> np.ndarray:
    steps = np.random.default_rng(0).uniform(-0.05, 0.05, (points - 1, len(JOINTS)))
    return np.vstack([np.zeros(len(JOINTS)), np.cumsum(steps, axis=0)])


def request(positions) -> RequestData:
    return RequestData(JOINTS, [PointData(tuple(map(float, row))) for row in positions])


class Streamer:
    """Ticks the planner every 1/rate s on the wall clock; records the lateness."""

    def __init__(self, planner: Planner, rate: float):
        self.planner, self.period = planner, 1.0 / rate
        self.lateness: dict[str, list[float]] = {"idle": [], "planning": []}
        self.recording: str | None = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self):
        deadline = time.monotonic() + self.period
        while not self._stop.is_set():
            time.sleep(max(deadline - time.monotonic(), 0.0))
            woke = time.monotonic()
            if self.recording:
                self.lateness[self.recording].append(woke - deadline)
            self.planner.tick(woke)
            deadline += self.period
            if woke - deadline > 1.0:      # a stall: do not replay it
                deadline = woke + self.period

    def stop(self):
        self._stop.set()
        self._thread.join()


def planned_after(planner: Planner, request_id: int, since: float) -> float:
    event = planner.wait_for_planning(request_id, 120.0)
    assert event is not None and event.outcome is Outcome.PLANNED, event
    return time.monotonic() - since


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=3)
    arguments = parser.parse_args()
    import yaml
    with open(config_file("pick_and_place.yaml")) as stream:
        short = request(yaml.safe_load(stream)["positions"])
    long = request(random_walk(arguments.points))

    results: dict[str, list[float]] = {k: [] for k in (
        "reference", "cancel", "supersede", "burst", "max_compute_time", "abandoned",
        "close")}
    lateness: dict[str, list[float]] = {"idle": [], "planning": []}
    for _ in range(arguments.repeats):
        parameters = PlannerParameters.from_values(
            {"worker": "process", "max_via_points": arguments.points + 1})
        planner = Planner(parameters)
        streamer = Streamer(planner, parameters.publish_rate)
        time.sleep(_WARM_UP)
        streamer.recording = "idle"
        time.sleep(3.0)
        streamer.recording = None
        start = time.monotonic()
        results["reference"].append(planned_after(planner, planner.submit(short, start),
                                                  start))
        planner.cancel(time.monotonic())

        streamer.recording = "planning"
        for case in ("cancel", "supersede"):
            planner.submit(long, time.monotonic())
            time.sleep(1.0)
            since = time.monotonic()
            if case == "cancel":
                planner.cancel(since)
            results[case].append(planned_after(planner, planner.submit(short, since), since))
            planner.cancel(time.monotonic())
            time.sleep(_WARM_UP)      # the new spare
        since = time.monotonic()
        burst = [planner.submit(short, since) for _ in range(BURST)]
        results["burst"].append(planned_after(planner, burst[-1], since))
        planner.cancel(time.monotonic())
        time.sleep(_WARM_UP)
        planner.update_parameters(parameters.replace({"max_compute_time": 1.0}))
        since = time.monotonic()
        slow = planner.submit(long, since)
        event = planner.wait_for_planning(slow, 120.0)
        assert event.outcome is Outcome.REJECTED and "max_compute_time" in event.reason
        results["abandoned"].append(time.monotonic() - since)
        since = time.monotonic()
        results["max_compute_time"].append(planned_after(
            planner, planner.submit(short, since), since))
        time.sleep(_WARM_UP)
        planner.submit(long, time.monotonic())
        time.sleep(1.0)
        streamer.recording = None
        since = time.monotonic()
        planner.close()
        results["close"].append(time.monotonic() - since)
        streamer.stop()
        for key in lateness:
            lateness[key] += streamer.lateness[key]

    reference = float(np.median(results["reference"]))
    print(f"{'case':<34} {'median s':>9} {'/ reference':>12}")
    labels = {"reference": "short request, idle worker",
              "cancel": "cancel -> short request planned",
              "supersede": "newer request -> it is planned",
              "burst": f"burst of {BURST} -> the last planned",
              "abandoned": "long plan start -> rejected (1 s)",
              "max_compute_time": "rejection -> short request planned",
              "close": "close() during a long plan"}
    for key, label in labels.items():
        median = float(np.median(results[key]))
        print(f"{label:<34} {median:9.3f} {median / reference:12.2f}")
    for key, label in (("idle", "idle"), ("planning", "during the cases above")):
        late = 1e3 * np.array(lateness[key])
        print(f"stream tick lateness, {label}: p50 {np.percentile(late, 50):.2f} ms, "
              f"p99 {np.percentile(late, 99):.2f} ms, max {late.max():.2f} ms "
              f"({len(late)} ticks)")


if __name__ == "__main__":
    main()
