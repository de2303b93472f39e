"""The simulated gantry (model, parameters, command, step clock) and the closed-loop harness
that runs the planner runtime against it in simulated time, without ROS."""
