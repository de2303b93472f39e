"""ROS-free execution pieces the nodes delegate to: requests, worker, stream, splice, gantry."""
