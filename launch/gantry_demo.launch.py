r"""The closed loop: the planner streaming to the simulated gantry, the gantry feeding back.

    ros2 launch traj5455_ros gantry_demo.launch.py \
        [planner_parameters:=FILE] [gantry_parameters:=FILE] [cycle:=CASE.yaml]
    ros2 run traj5455_ros traj5455_send \
        $(ros2 pkg prefix traj5455_ros)/share/traj5455_ros/config/pick_and_place.yaml

The repetitive variant, ``cycle:=`` a repetitive case (config/repetitive.yaml): the
planner gets the task as its cycle_* parameters, with the case's limits and method, and
the gantry starts at rest at the task's home; then

    ros2 service call /traj5455_planner/run_cycle std_srvs/srv/Trigger

Parameters come from the package's config/planner.yaml and config/gantry.yaml (or the
files given). The loop is wired here, whatever the files say: the gantry takes the
planner's joint_names (so the stream's joints always match) and reads the planner's
stream, and the planner's feedback_topic is the gantry's joint_states.

Both nodes run on ``traj5455_ros.nodes.middleware``'s choice (RMW_IMPLEMENTATION, else
Cyclone DDS where installed, else Fast DDS) with DDS kept on loopback, unless the
environment already sets those variables: the demo's loop lives on one machine.
"""

import json
import os
from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction, SetEnvironmentVariable
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from traj5455_ros.cases.case_file import RepetitiveCase, load_case_file
from traj5455_ros.cases.case_request import case_limit_values, cycle_parameter_values
from traj5455_ros.cases.node_parameter_file import load_node_parameters
from traj5455_ros.nodes import middleware

PACKAGE = "traj5455_ros"
PLANNER, GANTRY = "traj5455_planner", "traj5455_gantry"
STATES = "joint_states"     # what the gantry publishes
# the gantry's own (remappable) name for the stream it follows
GANTRY_COMMAND_TOPIC = "traj5455_planner/joint_trajectory"


def _nodes(context):
    planner_file = LaunchConfiguration("planner_parameters").perform(context)
    gantry_file = LaunchConfiguration("gantry_parameters").perform(context)
    joint_names = load_node_parameters(planner_file, PLANNER).get("joint_names", ["x", "y", "z"])
    task, home = _task(LaunchConfiguration("cycle").perform(context), joint_names)
    planner = Node(package=PACKAGE, executable="traj5455_planner", name=PLANNER, output="screen",
                   emulate_tty=True,
                   parameters=[planner_file, {"feedback_topic": STATES, **task}])
    gantry = Node(package=PACKAGE, executable="traj5455_gantry", name=GANTRY, output="screen",
                  emulate_tty=True, parameters=[gantry_file],
                  # not as a parameters dict: launch writes that to YAML with names such
                  # as y unquoted, which rcl's parser reads as booleans; JSON quotes them
                  ros_arguments=["-p", f"joint_names:={json.dumps(list(joint_names))}", *home],
                  remappings=[(GANTRY_COMMAND_TOPIC, f"{PLANNER}/joint_trajectory")])
    return [planner, gantry]


def _task(path: str, joint_names) -> tuple[dict, list[str]]:
    """The planner parameters of the repetitive case at ``path`` (its task, limits and
    method) and the gantry arguments that start it at the task's home; none for ''."""
    if not path:
        return {}, []
    case = load_case_file(path)
    if not isinstance(case, RepetitiveCase):
        raise RuntimeError(f"cycle: {path} is a via-point case; give a repetitive one "
                           f"(speed_up, cycle, slow_down)")
    limits = {name: list(values) for name, values in case_limit_values(case).items()
              if name != "joint_names"}
    task = {**cycle_parameter_values(case, joint_names), **limits,
            **({"method": case.method} if case.method else {})}
    home = task["cycle_speed_up"][:len(joint_names)]
    return task, ["-p", f"initial_positions:={json.dumps(home)}"]


def generate_launch_description() -> LaunchDescription:
    config = Path(get_package_share_directory(PACKAGE)) / "config"
    environment = [SetEnvironmentVariable(name, value)
                   for name, value in middleware.loopback_environment().items()
                   if name not in os.environ]
    return LaunchDescription([
        *environment,
        DeclareLaunchArgument("planner_parameters", default_value=str(config / "planner.yaml"),
                              description=f"Parameter file of the {PLANNER} node"),
        DeclareLaunchArgument("gantry_parameters", default_value=str(config / "gantry.yaml"),
                              description=f"Parameter file of the {GANTRY} node"),
        DeclareLaunchArgument("cycle", default_value="",
                              description="A repetitive case file (config/repetitive.yaml): "
                              "the task ~/run_cycle runs, the gantry at its home"),
        OpaqueFunction(function=_nodes),
    ])
