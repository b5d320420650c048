# The moving task (issue 25): the 6 x 6 x 8 cm box rides a cart along a conveyor table and is
# grasped on the move. The cart (a 4 x 4 x 2 cm plate under the box, inside its footprint)
# slides on the table top at the condition's velocity (speed 0-0.5 m/s, along the table either
# way, within +-15 deg); the box is carried by friction. The robot approaches across the table
# (from -x) and carries the box off it (no end above the table). The table top is 2 cm lower than the grasp scene's so that the box
# stands where the grasp scene's does (its centre at 0.79 m). World frame: z up, metres; the
# local frame of the conditions is the world translated to the grasp point at trajectory time 0.
name: moving
task: moving
ground_z_m: 0.0

tables:
  - name: conveyor          # 1.0 x 4.0 m: the box travels at most 0.65 m/s x 2.5 s along it
    type: box
    center_W_m: [0.0, 0.0, 0.365]
    size_m: [1.0, 4.0, 0.73]

object:                      # a free box resting on the cart
  center_W_m: [0.0, 0.0, 0.79]
  size_m: [0.06, 0.06, 0.08]
  mass_kg: 0.36              # nominal; the simulator randomizes 0.265-0.455 kg
  friction: 0.8

obstacles: []

grasp:
  depth_m: 0.025             # grasp point = object top-face centre minus this depth
  v_des_W_m_s: [0.0, 0.0, -0.1]  # end-effector velocity at the grasp relative to the object's
  o_des_W: [0.0, 0.0, 1.0]   # desired thrust direction at the grasp (level)

motion:                      # the cart (scene/task.h, MotionSpec)
  speed_max_m_s: 0.5         # the condition's speed: uniform in [0, this] ...
  heading_deg: 90.0          # ... along the table (+y) ...
  heading_spread_deg: 15.0   # ... within +-15 deg ...
  reversible: true           # ... either way
  change_speed_fraction: 0.3 # a mid-approach change: speed x (1 + u), |u| <= 0.3 ...
  change_heading_deg: 20.0   # ... heading turned by up to +-20 deg ...
  change_after_min_s: 0.3    # ... at a time uniform in [0.3, 1.2] s after the start
  change_after_max_s: 1.2
  cart_size_m: [0.04, 0.04, 0.02]
  cart_mass_kg: 1.0
  cart_accel_max_m_s2: 2.0   # a change is reached at this acceleration
  observation_rate_hz: 100.0 # the object's position is observed this often ...
  observation_noise_m: 0.001 # ... with this noise per sample on top of the profile's fixed error
  estimate_window_s: 0.2     # velocity = least-squares slope over this window

conditions:                  # platform start / end positions relative to the grasp point at t = 0
  family: local
  start_distance_min_m: 0.8
  start_distance_max_m: 2.5
  start_azimuth_deg: 60.0
  end_distance_min_m: 0.8
  end_distance_max_m: 2.5
  end_azimuth_deg: 180.0
  height_min_m: -0.4
  height_max_m: 1.0
