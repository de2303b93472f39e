"""traj5455_ros: minimum-time, jerk-continuous joint trajectories through via points.

``traj5455_ros.core`` is the ROS-free mathematics, ``traj5455_ros.runtime`` the ROS-free
execution pieces the nodes use, ``traj5455_ros.nodes`` the only modules that import rclpy.
"""

__version__ = "0.1.0"
