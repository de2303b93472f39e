"""The ROS environment of the rclpy tests: DDS on loopback, in a domain of each module's own.

The middleware is ``traj5455_ros.nodes.middleware``'s choice (``RMW_IMPLEMENTATION``, else
Cyclone DDS where installed, else Fast DDS), kept on loopback the way that module says,
in a domain chosen from the process id, so that concurrent runs on one machine, and the
test modules of one run, do not see each other's nodes. The middleware reads these
variables when a context initializes: ``Session`` sets them first, and ``environment``
passes them to subprocesses. Import this only after ``pytest.importorskip("rclpy")``.
"""

from __future__ import annotations

import os
import threading
import time
from pathlib import Path
from typing import Callable

import rclpy
from rclpy.context import Context
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node
from rclpy.task import Future

import traj5455_ros
from traj5455_ros.nodes import middleware

LOOPBACK = middleware.loopback_environment()
# Generous: discovery and a first plan take well under a second, but the machine may be
# busy with a build; every wait polls a condition and returns as soon as it holds.
TIMEOUT = 20.0
# The test modules that talk over DDS, each in its own domain.
_MODULES = ("test_planner_node", "test_gantry_node", "test_conversions", "test_spin",
            "test_follow_joint_trajectory", "test_run_cycle",
            "test_joint_trajectory_controller")
# Domains 1..100: ROS recommends at most 101 on Linux (higher ones' ports can collide
# with the ephemeral range); 0, everyone's default, is avoided.
_RUNS = 100 // len(_MODULES)


def middleware() -> dict[str, str]:
    """``LOOPBACK``, unless RMW_IMPLEMENTATION is set: the pip wheels bring Fast DDS only
    (``RMW_IMPLEMENTATION=rmw_fastrtps_cpp``), which LOCALHOST discovery alone keeps on
    loopback."""
    chosen = os.environ.get("RMW_IMPLEMENTATION")
    return {**LOOPBACK, "RMW_IMPLEMENTATION": chosen} if chosen else dict(LOOPBACK)


def domain_id(module: str) -> int:
    """The domain of test module ``module`` (its ``__name__``) in this run."""
    return 1 + (os.getpid() % _RUNS) * len(_MODULES) + _MODULES.index(module.rpartition(".")[2])


def environment(domain: int) -> dict[str, str]:
    """``os.environ`` for a subprocess: loopback DDS in ``domain``, unbuffered output (so
    that it can be read as it comes)."""
    return {**os.environ, **middleware(), "ROS_DOMAIN_ID": str(domain), "PYTHONUNBUFFERED": "1"}


def package_environment(domain: int) -> dict[str, str]:
    """``environment`` with the traj5455_ros this test imports first on the Python path,
    for ``python -m traj5455_ros...``. Not for ``ros2 run``/``ros2 launch``: their entry
    point scripts look the package's metadata up on that path, and a source tree may hold
    a stale ``*.egg-info`` that lacks them."""
    package_parent = str(Path(traj5455_ros.__file__).resolve().parents[1])
    python_path = os.pathsep.join(filter(None, [package_parent, os.environ.get("PYTHONPATH")]))
    return {**environment(domain), "PYTHONPATH": python_path}


def wait_for(condition: Callable[[], object], timeout: float = TIMEOUT) -> bool:
    """Poll ``condition`` until it is true (True) or ``timeout`` s have passed (False)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.02)
    return bool(condition())


class Session:
    """An rclpy context of its own in ``domain``, spun by a multi-threaded executor in a
    background thread. ``add`` nodes created with ``context=session.context``; ``close``
    ends the spin, then shuts executor, nodes and context down in that order (stopping
    a running spin otherwise races with it, see ``traj5455_ros.nodes.spin``)."""

    def __init__(self, domain: int, threads: int = 4):
        os.environ.update(middleware())
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.executor = MultiThreadedExecutor(num_threads=threads, context=self.context)
        self._nodes: list[Node] = []
        self._stop = Future()
        self._spinner = threading.Thread(target=self.executor.spin_until_future_complete,
                                         args=(self._stop,), daemon=True)
        self._spinner.start()

    def add(self, node: Node) -> Node:
        self._nodes.append(node)
        self.executor.add_node(node)
        return node

    def node(self, name: str) -> Node:
        """A new plain node in this session (a probe or a client)."""
        return self.add(rclpy.create_node(name, context=self.context))

    def close(self) -> None:
        self._stop.set_result(None)
        self._spinner.join(timeout=TIMEOUT)
        self.executor.shutdown()
        for node in self._nodes:
            node.destroy_node()
        rclpy.try_shutdown(context=self.context)
