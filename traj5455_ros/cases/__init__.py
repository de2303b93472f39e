"""Case files: via-point cases and node parameter files read from YAML, and a case as the
planner's request."""
