# Parameters of the planner node (`ros2 run traj5455_ros traj5455_planner --ros-args
# --params-file config/planner.yaml`, or launch/planner.launch.py). Every parameter is listed; the table
# with types, ranges and descriptions is traj5455_ros/runtime/parameters.py
# (`python3 -m traj5455_ros.runtime.parameters` prints it). Values here are the defaults,
# except via_points (the pick & place of config/pick_and_place.yaml, for ~/plan).
# Write doubles with a decimal point (100.0, not 100): ROS parameters are typed and an
# integer is refused for a double. Limits: one value for all joints, or one per joint.
traj5455_planner:
  ros__parameters:
    joint_names: ['x', 'y', 'z']    # quoted: YAML 1.1 reads an unquoted y as a boolean
    max_velocity: [0.225]           # m/s (the paper's Table 1)
    max_acceleration: [2.4]         # m/s^2
    max_jerk: [2.4]                 # m/s^3
    method: '5455'                  # 5455, 545, 5555, bspl5j; 434, 445, spl3j from rest only (quoted)
    cost: 'time'                    # time, time_jerk or time_energy
    time_weight: 1.0
    jerk_weight: 1.0
    energy_weight: 1.0
    publish_rate: 100.0             # Hz
    window_size: 10                 # points ahead per ~/joint_trajectory message (0.1 s at 100 Hz)
    feedback_topic: 'joint_states'
    start_tolerance: 0.001          # m
    max_tracking_error: 0.05        # m
    feedback_timeout: 0.5           # s
    worker: 'process'               # process or thread
    max_via_points: 1000            # bounds of a request: rejected, with the bound, beyond them
    max_duration: 600.0             # s
    max_planned_trajectory_points: 100000
    max_compute_time: 30.0          # s, then the plan is abandoned
    goal_timing: 'retime'           # ~/follow_joint_trajectory: retime (minimum time) or keep
    path_position_tolerance: 0.0    # m, 0: not checked
    goal_position_tolerance: 0.0    # m, 0: not checked
    goal_time_tolerance: 1.0        # s
    # the ~/run_cycle task, row-major N x J (empty here: send_via_points config/repetitive.yaml
    # sets them, or launch gantry_demo.launch.py cycle:=config/repetitive.yaml)
    cycle_speed_up: []
    cycle_points: []
    cycle_slow_down: []
    cycle_repetitions: 1            # 0: until cancelled
    # row-major N x J, joint_names order: pick, lift, leave, travel, travel, approach,
    # above the place position, place
    via_points: [0.00, 0.00, 0.00,
                 0.00, 0.00, 0.10,
                 0.08, 0.05, 0.18,
                 0.25, 0.15, 0.20,
                 0.45, 0.27, 0.20,
                 0.62, 0.37, 0.18,
                 0.70, 0.42, 0.10,
                 0.70, 0.42, 0.00]
