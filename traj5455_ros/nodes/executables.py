"""The console scripts ``traj5455_planner``, ``traj5455_gantry`` and ``traj5455_send``.

Each imports its node module only when run, so that where rclpy (or a message package) is
missing it prints one line naming the missing package and exits 1 instead of a traceback.
pip installs these scripts into every environment that installs the package, ROS or not.
"""

from __future__ import annotations

import importlib
import sys

EXIT_NO_ROS = 1
_INSTALL_HINT = ("install ROS 2 Jazzy's Python packages (pip install 'traj5455_ros[ros]') "
                 "or source a ROS 2 Jazzy install (source /opt/ros/jazzy/setup.bash)")


def _run(executable: str, module: str) -> int:
    try:
        node_module = importlib.import_module(f"traj5455_ros.nodes.{module}")
    except ModuleNotFoundError as error:
        if error.name is None or error.name.startswith("traj5455_ros"):
            raise
        print(f"{executable}: needs the Python package {error.name.partition('.')[0]!r}, "
              f"which is not installed: {_INSTALL_HINT}", file=sys.stderr)
        return EXIT_NO_ROS
    return node_module.main()


def planner() -> int:
    return _run("traj5455_planner", "planner_node")


def gantry() -> int:
    return _run("traj5455_gantry", "gantry_node")


def send() -> int:
    return _run("traj5455_send", "send_via_points")
