# A repetitive task (the paper's three-phase procedure): a speed-up phase from rest at the
# home position to the cycle's first point, a pick-and-place cycle repeated `repetitions`
# times (its first and last points coincide; it is planned once, with the same velocity,
# acceleration and jerk at both ends so that it repeats with continuous jerk), and a
# slow-down phase back to rest at home. The last point of each phase is the first of the
# next. The geometry is ours (the paper gives none); limits are the paper's Table 1.
name: repetitive
units: m
method: "5455"
joint_names: ['x', 'y', 'z']     # quoted: other YAML readers take an unquoted y for a boolean
repetitions: 10
speed_up:
  - [0.00, 0.00, 0.15]    # home, at rest
  - [0.05, 0.05, 0.12]
  - [0.10, 0.10, 0.02]    # the cycle's first point
cycle:
  - [0.10, 0.10, 0.02]    # pick
  - [0.10, 0.10, 0.10]    # lift
  - [0.30, 0.20, 0.10]    # over the place position
  - [0.30, 0.20, 0.02]    # place
  - [0.20, 0.15, 0.12]    # back, at height
  - [0.10, 0.10, 0.02]    # pick again
slow_down:
  - [0.10, 0.10, 0.02]    # the cycle's last point
  - [0.05, 0.05, 0.12]
  - [0.00, 0.00, 0.15]    # home, at rest
limits:
  velocity: 0.225         # m/s
  acceleration: 2.4       # m/s²
  jerk: 2.4               # m/s³
