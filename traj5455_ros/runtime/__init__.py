"""ROS-free planner execution the planner node delegates to: requests, jobs, worker, splice,
timeline, stream, supervision, outcomes, the planner and its parameters."""
