"""Start the planner node with a parameter file (default: the package's config/planner.yaml).

    ros2 launch traj5455_ros planner.launch.py [parameters:=/path/to/planner.yaml]

The middleware is ``traj5455_ros.nodes.middleware``'s choice (RMW_IMPLEMENTATION, else
Cyclone DDS where installed, else Fast DDS). Discovery is left to the environment: next to
a real controller the planner may have to reach another machine.
"""

import os

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, SetEnvironmentVariable
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare

from traj5455_ros.nodes import middleware


def generate_launch_description() -> LaunchDescription:
    parameters = DeclareLaunchArgument(
        "parameters",
        default_value=PathJoinSubstitution(
            [FindPackageShare("traj5455_ros"), "config", "planner.yaml"]),
        description="Parameter file of the traj5455_planner node")
    planner = Node(package="traj5455_ros", executable="traj5455_planner", name="traj5455_planner",
                   parameters=[LaunchConfiguration("parameters")], output="screen",
                   emulate_tty=True)
    rmw = [] if "RMW_IMPLEMENTATION" in os.environ else [
        SetEnvironmentVariable("RMW_IMPLEMENTATION", middleware.chosen())]
    return LaunchDescription([*rmw, parameters, planner])
