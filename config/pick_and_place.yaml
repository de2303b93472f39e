# Pick & place on a 3-axis Cartesian gantry (the paper's first experiment, 8 via points):
# pick, lift in two steps, travel at height through two points, lower in two steps, place.
# The paper (Boscariol, Gasparetto & Zanotto 2012) does not publish its via points: this
# geometry is ours, sized so that minimum-time plans take a few seconds as in its Table 2.
# Limits are the paper's Table 1, the same on every axis.
name: pick_and_place
units: m
joint_names: ['x', 'y', 'z']     # quoted: other YAML readers take an unquoted y for a boolean
positions:
  - [0.00, 0.00, 0.00]    # pick
  - [0.00, 0.00, 0.10]    # lifted clear of the part
  - [0.08, 0.05, 0.18]    # leaving, still climbing
  - [0.25, 0.15, 0.20]    # travel at height
  - [0.45, 0.27, 0.20]    # travel at height
  - [0.62, 0.37, 0.18]    # approaching, descending
  - [0.70, 0.42, 0.10]    # above the place position
  - [0.70, 0.42, 0.00]    # place
limits:
  velocity: 0.225         # m/s
  acceleration: 2.4       # m/s²
  jerk: 2.4               # m/s³
