"""traj5455_ros: minimum-time, jerk-continuous joint trajectories through via points.

``traj5455_ros.core`` is the ROS-free mathematics, ``traj5455_ros.runtime`` the ROS-free
planner execution the nodes use, ``traj5455_ros.simulation`` the simulated gantry and the
closed loop, ``traj5455_ros.cases`` case files, ``traj5455_ros.common`` what several of them
share, ``traj5455_ros.nodes`` the only modules that import rclpy, ``traj5455_ros.cli`` the
``traj5455`` command.
"""

from importlib.metadata import PackageNotFoundError, version

try:    # package.xml's version, which setup.py reads
    __version__ = version(__name__)
except PackageNotFoundError:        # a source tree on sys.path, never installed
    __version__ = "unknown"
