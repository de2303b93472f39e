"""The ROS 2 layer: the only modules that import rclpy and message types. Kept thin."""
