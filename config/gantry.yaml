# Parameters of the simulated gantry (`ros2 run traj5455_ros traj5455_gantry --ros-args
# --params-file config/gantry.yaml`). Every parameter is listed with its default; the
# table with ranges and descriptions is traj5455_ros/simulation/gantry_parameters.py
# (`python3 -m traj5455_ros.simulation.gantry_parameters` prints it). All are read-only: the
# plant is built once, at start-up. Write doubles with a decimal point (200.0, not 200):
# ROS parameters are typed and an integer is refused for a double.
traj5455_gantry:
  ros__parameters:
    joint_names: ['x', 'y', 'z']         # quoted: YAML 1.1 reads an unquoted y as a boolean
    initial_positions: [0.0, 0.0, 0.0]   # m, at rest
    state_rate: 200.0                    # Hz: model step and joint_states rate
    frame_id: 'base_link'
    # Servo: x'' = wn^2 (u(t - step) - x) - 2 zeta wn x'; one value for all joints or one each.
    servo_bandwidth: [50.26548245743669]  # rad/s (2 pi 8 Hz)
    servo_damping: [0.9]
    # End-effector flexible mode carried by each axis (a lightly damped 6 Hz payload).
    mode_frequency: [6.0]                # Hz
    mode_damping: [0.02]
    rigid_joints: []                     # joints without the mode; empty: all carry it
    masses: [10.0]                       # kg; effort = mass * acceleration
    position_min: []                     # m, command limits; empty: unlimited
    position_max: []
    noise_std: 0.0                       # m, on measured positions
    velocity_noise_std: 0.0              # m/s
    acceleration_noise_std: 0.0          # m/s^2, axis and end effector
    seed: 0
