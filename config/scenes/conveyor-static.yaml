# The moving scene's conveyor geometry for a static grasp (issue 25's comparison): the same
# 1.0 x 4.0 m table with its top at 0.75 m and the box standing on it where the moving scene's
# cart holds it (centre 0.79 m), no cart, no motion; the grasp task, so today's grasp prior
# (6 inputs) plans it. `talon eval init --scene config/scenes/conveyor-static.yaml --methods
# online --conditions 400 --seed 900 --fly` (docs/RESULTS.md, "Moving objects").
name: conveyor-static
task: grasp
ground_z_m: 0.0

tables:
  - name: conveyor          # 1.0 x 4.0 m: the box travels at most 0.65 m/s x 2.5 s along it
    type: box
    center_W_m: [0.0, 0.0, 0.375]
    size_m: [1.0, 4.0, 0.75]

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

