# Seven via points on a circle (the paper's second experiment): radius 0.15 m about
# (0.30, 0.30, 0.15) m, in a plane tilted 35° about the X axis so that all three axes
# move; points every 60°, the first and last coinciding (one full turn, rest to rest).
# The paper (Boscariol, Gasparetto & Zanotto 2012) does not publish its via points: this
# geometry is ours, sized so that minimum-time plans take a few seconds as in its Table 3.
# Limits are the paper's Table 1, the same on every axis.
name: circle
units: m
joint_names: ['x', 'y', 'z']     # quoted: other YAML readers take an unquoted y for a boolean
positions:
  - [0.4500, 0.3000, 0.1500]    #   0°
  - [0.3750, 0.4064, 0.2245]    #  60°
  - [0.2250, 0.4064, 0.2245]    # 120°
  - [0.1500, 0.3000, 0.1500]    # 180°
  - [0.2250, 0.1936, 0.0755]    # 240°
  - [0.3750, 0.1936, 0.0755]    # 300°
  - [0.4500, 0.3000, 0.1500]    # 360°
limits:
  velocity: 0.225         # m/s
  acceleration: 2.4       # m/s²
  jerk: 2.4               # m/s³
