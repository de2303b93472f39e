"""The planner node's CPU under simulated time, against a plain rclpy node in the same run.

    python3 benchmarks/bench_sim_clock.py [--rates 100 1000] [--seconds 5] [--domain 18]

This process publishes /clock at each rate (simulated time from 1000 s at half the wall
clock's rate; a simulator such as Gazebo publishes it at 1 kHz). For each rate, two
processes run in turn with ``use_sim_time:=true``, on the middleware
``traj5455_ros.nodes.middleware`` chooses, DDS on loopback:

* ``traj5455_planner`` (default parameters), idle: its stream thread takes /clock;
* the reference: a node with nothing of its own, spun by rclpy's two-thread
  ``MultiThreadedExecutor`` as the planner's executor is, whose TimeSource takes /clock
  through the executor as in every rclpy node.

Printed per rate: each one's CPU in % of a core (/proc, over ``--seconds`` after a settling
time), their ratio, and whether the planner's clock followed /clock (its /diagnostics
stamped in simulated time).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench_node_timing import cpu_seconds  # noqa: E402
from traj5455_ros.nodes import middleware  # noqa: E402

SIM_START, SIM_RATE = 1000.0, 0.5
SETTLE = 4.0        # s for a process to start and its discovery to settle

REFERENCE = """
import rclpy
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node
rclpy.init()
executor = MultiThreadedExecutor(num_threads=2)
executor.add_node(Node("bench_sim_clock_reference"))
try:
    executor.spin()
except KeyboardInterrupt:
    pass
"""


def cpu_percent(command: list[str], environment: dict[str, str], seconds: float) -> float:
    process = subprocess.Popen(command, env=environment, stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL)
    try:
        time.sleep(SETTLE)
        used, start = cpu_seconds(process.pid), time.monotonic()
        time.sleep(seconds)
        return 100 * (cpu_seconds(process.pid) - used) / (time.monotonic() - start)
    finally:
        process.terminate()
        process.wait()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rates", type=float, nargs="+", default=[100.0, 1000.0])
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--domain", type=int, default=18)
    arguments = parser.parse_args()
    environment = {**os.environ, **middleware.loopback_environment(),
                   "ROS_DOMAIN_ID": str(arguments.domain)}
    os.environ.update(environment)     # before rclpy loads: the middleware is chosen then

    import rclpy
    from builtin_interfaces.msg import Time
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.executors import SingleThreadedExecutor
    from rosgraph_msgs.msg import Clock

    rclpy.init(domain_id=arguments.domain)
    node = rclpy.create_node("bench_sim_clock")
    clock_publisher = node.create_publisher(Clock, "/clock", 10)
    stamps: list[float] = []
    node.create_subscription(DiagnosticArray, "/diagnostics", lambda message: stamps.append(
        message.header.stamp.sec + message.header.stamp.nanosec * 1e-9), 10)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    stop = threading.Event()

    def publish_clock(period: float) -> None:
        wall_start = time.monotonic()
        while not stop.is_set():
            sec, fraction = divmod(SIM_START + SIM_RATE * (time.monotonic() - wall_start), 1.0)
            clock_publisher.publish(Clock(clock=Time(sec=int(sec), nanosec=int(fraction * 1e9))))
            time.sleep(period)

    def spin() -> None:
        while not stop.is_set():
            executor.spin_once(timeout_sec=0.1)

    planner = [sys.executable, "-m", "traj5455_ros.nodes.planner_node", "--ros-args",
               "-p", "use_sim_time:=true"]
    reference = [sys.executable, "-c", REFERENCE, "--ros-args", "-p", "use_sim_time:=true"]
    print(f"RMW {middleware.chosen()}; /clock from {SIM_START:g} s at {SIM_RATE:g}x the wall "
          f"clock; CPU in % of a core over {arguments.seconds:g} s")
    print(f"{'/clock Hz':>10} {'planner %':>10} {'reference %':>12} {'ratio':>7}  "
          f"planner's clock followed /clock")
    for hz in arguments.rates:
        stop.clear()
        threads = [threading.Thread(target=publish_clock, args=(1.0 / hz,)),
                   threading.Thread(target=spin)]
        for thread in threads:
            thread.start()
        stamps.clear()
        ours = cpu_percent(planner, environment, arguments.seconds)
        followed = bool(stamps) and min(stamps) >= SIM_START
        theirs = cpu_percent(reference, environment, arguments.seconds)
        stop.set()
        for thread in threads:
            thread.join()
        print(f"{hz:10g} {ours:10.1f} {theirs:12.1f} {ours / theirs:7.2f}  "
              f"{'yes' if followed else 'NO'} ({len(stamps)} diagnostics)")
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
