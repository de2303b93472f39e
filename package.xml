<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>traj5455_ros</name>
  <version>0.1.0</version>
  <description>Minimum-time, jerk-continuous joint trajectories through via points (the 5455 method and a non-oscillating 5555), planned off the executor and streamed as trajectory_msgs/JointTrajectory; with a simulated gantry.</description>
  <maintainer email="maintainers@traj5455.dev">traj5455_ros maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- what traj5455_ros/ and launch/ import (test/test_install_layout.py checks both ways) -->
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <!-- ~/follow_joint_trajectory; the planner runs without it (one warning) -->
  <exec_depend>control_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <!-- the launch test runs `ros2 launch` and `ros2 run` -->
  <test_depend>ros2launch</test_depend>
  <test_depend>ros2run</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
