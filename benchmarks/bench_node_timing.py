"""The planner node's timing in the closed loop, with the gantry and a subscriber running.

    python3 benchmarks/bench_node_timing.py [--runs 10] [--idle 10] [--domain 17]

Starts ``traj5455_gantry`` (200 Hz joint_states) and ``traj5455_planner`` (default
parameters, 100 Hz stream, feedback from the gantry) as processes of their own, as a
user would, on the middleware ``traj5455_ros.nodes.middleware`` chooses (set
RMW_IMPLEMENTATION to pick one), DDS on loopback; this process is the subscriber (the
stream, /diagnostics, joint_states). Then:

* idle: the planner's CPU (its process alone, /proc) with feedback arriving;
* ``--runs`` times the closed loop: ``traj5455_send config/pick_and_place.yaml``, and
  1.2 s into its motion a second request published by this process (the same via
  points, so it starts by turning back); the first must end superseded, the second
  completed, under the default max_tracking_error. The planner's CPU while streaming is
  taken from these motions. One more run goes first and is reported apart ("cold"): the
  worker's first plan includes its process start-up, and the splice lead, which follows
  the compute times seen, is then long enough to start the second request only after the
  first motion ends.

Printed: medians and p99 of the stream's period error (from the stamps of consecutive
~/joint_trajectory messages: each is stamped with the clock time its tick ran), of the
/diagnostics interval, and of the feedback-to-supervision delay (the planner runs
instrumented: clock time its feedback handler starts minus the JointState's stamp; while
it supervises, and apart while idle, when the stream thread takes the feedback only every
0.1 s and the subscription keeps the last 5 messages),
beside the same delay at this process's plain subscriber as the reference (the gantry's
own lateness and the transport, which no planner can beat); the planner's CPU; the
machine's load average, and what else used CPU meanwhile.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from traj5455_ros.nodes import middleware  # noqa: E402
from traj5455_ros.runtime.outcome import FINAL  # noqa: E402

CASE = ROOT / "config" / "pick_and_place.yaml"
SECOND_REQUEST_AFTER = 1.2      # s into the first motion
TICKS = os.sysconf("SC_CLK_TCK")


def instrumented_planner(delays_file: str) -> int:
    """The planner node, recording each feedback's delay (callback start − stamp) and
    whether the runtime was supervising then (a request open or a motion running)."""
    from traj5455_ros.nodes import planner_node

    delays: list[tuple[int, bool]] = []
    on_feedback = planner_node.PlannerNode._on_feedback

    def timed(node, message):
        now = node.get_clock().now().nanoseconds
        stamp = message.header.stamp
        delays.append((now - (stamp.sec * 1_000_000_000 + stamp.nanosec),
                       node._planner.needs_ticks(node._now())))
        on_feedback(node, message)

    planner_node.PlannerNode._on_feedback = timed
    try:
        return planner_node.main(sys.argv[:1] + sys.argv[3:])
    finally:
        Path(delays_file).write_text(json.dumps(delays))


def cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()
    return (int(fields[11]) + int(fields[12])) / TICKS      # utime + stime


def busiest_other_processes(before: dict[int, tuple[str, float]], mine: set[int],
                            seconds: float, top: int = 5) -> list[str]:
    after = process_cpu()
    used = [(after[pid][1] - before[pid][1], after[pid][0]) for pid in after
            if pid in before and pid not in mine]
    return [f"{name} {100 * cpu / seconds:.0f}%" for cpu, name in sorted(used, reverse=True)[:top]
            if cpu > 0]


def process_cpu() -> dict[int, tuple[str, float]]:
    table = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            text = stat.read_text()
        except OSError:
            continue
        fields = text.rpartition(")")[2].split()
        try:
            command = (stat.parent / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:
            continue
        name = " ".join(Path(word).name if i == 0 else word
                        for i, word in enumerate(command.split()[:3]))[:60]
        table[int(stat.parent.name)] = (name or text[text.index("(") + 1:text.rindex(")")],
                                        (int(fields[11]) + int(fields[12])) / TICKS)
    return table


def percentiles(values, scale=1.0) -> str:
    values = np.asarray(values, dtype=float) * scale
    if not len(values):
        return "n/a"
    return (f"median {np.median(values):7.3f}  p99 {np.percentile(values, 99):7.3f}  "
            f"max {values.max():7.3f}  (n={len(values)})")


class Subscriber:
    """The third process's role: reads the stream, /diagnostics and joint_states."""

    def __init__(self, domain: int):
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
        from rclpy.executors import SingleThreadedExecutor
        from sensor_msgs.msg import JointState
        from trajectory_msgs.msg import JointTrajectory

        from traj5455_ros.nodes.conversions import REQUEST_QOS

        self.rclpy = rclpy
        rclpy.init(domain_id=domain)
        self.node = rclpy.create_node("bench_node_timing")
        self.stream_stamps: list[int] = []
        self.diagnostics: list[float] = []
        self.states = 0
        self.state_delays: list[int] = []    # the reference: arrival here − stamp, ns
        self.node.create_subscription(JointTrajectory, "/traj5455_planner/joint_trajectory",
                                      self._on_stream, 100)
        self.node.create_subscription(DiagnosticArray, "/diagnostics",
                                      lambda _: self.diagnostics.append(time.monotonic()), 10)
        self.node.create_subscription(JointState, "/joint_states", self._on_state, 100)
        self.outcomes: list[tuple[str, str, str]] = []  # (request id, outcome word, reason)
        self.node.create_subscription(DiagnosticStatus, "/traj5455_planner/outcome",
                                      self._on_outcome, 1000)
        self.requests = self.node.create_publisher(
            JointTrajectory, "/traj5455_planner/via_points", REQUEST_QOS)
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._running = True
        self._thread.start()

    def _on_stream(self, message) -> None:
        self.stream_stamps.append(message.header.stamp.sec * 1_000_000_000
                                  + message.header.stamp.nanosec)

    def _on_outcome(self, status) -> None:
        values = {kv.key: kv.value for kv in status.values}
        self.outcomes.append((values.get("request_id", "?"), status.message,
                              values.get("reason", "")))

    def _on_state(self, message) -> None:
        self.states += 1
        stamp = message.header.stamp
        self.state_delays.append(self.node.get_clock().now().nanoseconds
                                 - (stamp.sec * 1_000_000_000 + stamp.nanosec))

    def _spin(self) -> None:
        while self._running:
            self.executor.spin_once(timeout_sec=0.1)

    def close(self) -> None:
        self._running = False
        self._thread.join()
        self.executor.shutdown()
        self.node.destroy_node()
        self.rclpy.try_shutdown()


def stream_period_errors(stamps: list[int], period_ns: int) -> np.ndarray:
    """|interval − period| in s between consecutive stream messages of one motion (a gap
    longer than 10 periods separates motions)."""
    intervals = np.diff(np.asarray(stamps, dtype=np.int64))
    intervals = intervals[intervals < 10 * period_ns]
    return np.abs(intervals - period_ns) / 1e9


def run_send(environment: dict[str, str]) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "traj5455_ros.nodes.send_via_points",
                             str(CASE), "--timeout", "60"], env=environment,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def final_outcome(outcomes: list[tuple[str, str, str]], request_id: str) -> str:
    finals = [word for rid, word, _ in outcomes if rid == request_id
              and word in {outcome.value for outcome in FINAL}]
    return finals[-1] if len(finals) == 1 else f"{finals} (not one final outcome)"


def main() -> int:
    if len(sys.argv) > 2 and sys.argv[1] == "--instrumented-planner":
        return instrumented_planner(sys.argv[2])
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=10)
    parser.add_argument("--idle", type=float, default=10.0, help="s of idle measurement")
    parser.add_argument("--domain", type=int, default=17, help="ROS_DOMAIN_ID")
    arguments = parser.parse_args()

    environment = {**os.environ, **middleware.loopback_environment(),
                   "ROS_DOMAIN_ID": str(arguments.domain), "PYTHONUNBUFFERED": "1",
                   "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT),
                                                               os.environ.get("PYTHONPATH")]))}
    os.environ.update(environment)
    rmw = environment["RMW_IMPLEMENTATION"]
    delays_file = Path(tempfile.mkdtemp()) / "delays.json"
    load_before = os.getloadavg()
    gantry = subprocess.Popen([sys.executable, "-m", "traj5455_ros.nodes.gantry_node"],
                              env=environment, stdout=subprocess.DEVNULL,
                              stderr=subprocess.STDOUT, start_new_session=True)
    planner = subprocess.Popen([sys.executable, __file__, "--instrumented-planner",
                                str(delays_file), "--ros-args", "-p", "feedback_topic:=joint_states"],
                               env=environment, stdout=subprocess.DEVNULL,
                               stderr=subprocess.STDOUT, start_new_session=True)
    subscriber = Subscriber(arguments.domain)
    words = []
    streaming_cpu = []
    try:
        deadline = time.monotonic() + 30
        while (not subscriber.states or not subscriber.diagnostics) \
                and time.monotonic() < deadline:
            time.sleep(0.1)
        time.sleep(2.0)                 # start-up and discovery settle
        # the planner's process id: the bootstrapper of the ROS wheels re-execs in place
        everything = process_cpu()
        idle_start, t0 = cpu_seconds(planner.pid), time.monotonic()
        time.sleep(arguments.idle)
        idle_cpu = (cpu_seconds(planner.pid) - idle_start) / (time.monotonic() - t0)
        others_idle = busiest_other_processes(everything, {os.getpid(), planner.pid, gantry.pid},
                                              time.monotonic() - t0)

        everything = process_cpu()
        loop_start = time.monotonic()
        from traj5455_ros.nodes.conversions import request_message
        from traj5455_ros.cases.case_file import load_case_file
        from traj5455_ros.cases.case_request import case_request
        second_request = request_message(case_request(load_case_file(str(CASE))))
        for _ in range(arguments.runs + 1):
            seen = len(subscriber.outcomes)
            first = run_send(environment)
            # the second request 1.2 s into the first motion: wait for the stream to start
            count = len(subscriber.stream_stamps)
            while len(subscriber.stream_stamps) == count and first.poll() is None:
                time.sleep(0.002)
            time.sleep(SECOND_REQUEST_AFTER)
            motion_start, cpu_start = time.monotonic(), cpu_seconds(planner.pid)
            subscriber.requests.publish(second_request)
            first.communicate(timeout=90)
            ids = []
            while time.monotonic() < motion_start + 60:
                ids = sorted({rid for rid, _, _ in subscriber.outcomes[seen:]}, key=int)
                if len(ids) == 2 and final_outcome(subscriber.outcomes, ids[1]) in (
                        outcome.value for outcome in FINAL):
                    break
                time.sleep(0.01)
            streaming_cpu.append((cpu_seconds(planner.pid) - cpu_start)
                                 / (time.monotonic() - motion_start))
            words.append(tuple(final_outcome(subscriber.outcomes, rid) for rid in ids))
            if words[-1] != ("superseded", "completed"):
                print(f"run {len(words) - 1 or 'cold'}: outcomes {subscriber.outcomes[seen:]}",
                      flush=True)
            time.sleep(0.5)
        loop_seconds = time.monotonic() - loop_start
        others_loop = busiest_other_processes(everything, {os.getpid(), planner.pid, gantry.pid},
                                              loop_seconds)
        gantry_cpu = cpu_seconds(gantry.pid)
    finally:
        for process in (planner, gantry):
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGINT)
        for process in (planner, gantry):
            process.wait(timeout=20)
        subscriber.close()
    load_after = os.getloadavg()
    delays, supervising = np.asarray(json.loads(delays_file.read_text()), dtype=float).T
    delays /= 1e9

    period_ns = 10_000_000
    diagnostics = np.diff(subscriber.diagnostics)
    cold, words, streaming_cpu = words[0], words[1:], streaming_cpu[1:]
    completed = words.count(("superseded", "completed"))
    print(f"middleware {rmw}; {os.cpu_count()} cores; load average "
          f"{load_before[0]:.2f} before, {load_after[0]:.2f} after")
    print(f"planner CPU idle (200 Hz feedback)   {100 * idle_cpu:6.1f} % of a core")
    print(f"planner CPU streaming (100 Hz)       median {100 * np.median(streaming_cpu):6.1f} %"
          f"  max {100 * max(streaming_cpu):6.1f} % of a core")
    print(f"stream period error, ms              "
          f"{percentiles(stream_period_errors(subscriber.stream_stamps, period_ns), 1e3)}")
    print(f"/diagnostics interval, s             {percentiles(diagnostics)};"
          f" within 1 s ± 10 %: {np.mean(np.abs(diagnostics - 1.0) <= 0.1):.0%}")
    print(f"feedback-to-supervision delay, ms    "
          f"{percentiles(delays[supervising == 1], 1e3)}")
    print(f"  idle feedback, ms                  {percentiles(delays[supervising == 0], 1e3)}")
    print(f"  reference: joint_states arrival at this subscriber − stamp, ms "
          f"{percentiles(np.asarray(subscriber.state_delays) / 1e9, 1e3)}")
    print(f"closed loop superseded + completed   {completed} of {len(words)}"
          + ("" if completed == len(words) else f": {words}")
          + f"   (cold first run: {' + '.join(cold)})")
    print(f"gantry CPU over the whole run        {gantry_cpu:.1f} s")
    print(f"other load while idle:   {', '.join(others_idle) or 'none'}")
    print(f"other load in the loop:  {', '.join(others_loop) or 'none'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
