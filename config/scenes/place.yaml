# The place leg of a mission (the paper's real-world validation, Collect the Boxes): the
# platform starts with the 6 x 6 x 8 cm box in its gripper and releases it at t_g just above
# the floor of the collection box, an open crate on the ground (0.40 m inside, walls 15 cm high
# above a 1.5 cm floor). The crate's floor and walls are tables here, so every collision term of
# the planner and the simulator's contact classes treat them as the scene's solids.
# The object's pose is its target: resting upright on the crate's floor. At t_g the end
# effector is at the grasp point of that pose raised by place.drop_m (the release point, the
# origin of the local frame).
# World frame: z up, metres.
name: place
task: place
ground_z_m: 0.0

tables:                      # the collection box: floor, walls at +x, -x, +y, -y
  - {name: crate_floor, type: box, center_W_m: [0.0, 0.0, 0.0075], size_m: [0.43, 0.43, 0.015]}
  - {name: crate_wall_px, type: box, center_W_m: [0.2075, 0.0, 0.0825], size_m: [0.015, 0.43, 0.165]}
  - {name: crate_wall_nx, type: box, center_W_m: [-0.2075, 0.0, 0.0825], size_m: [0.015, 0.43, 0.165]}
  - {name: crate_wall_py, type: box, center_W_m: [0.0, 0.2075, 0.0825], size_m: [0.40, 0.015, 0.165]}
  - {name: crate_wall_ny, type: box, center_W_m: [0.0, -0.2075, 0.0825], size_m: [0.40, 0.015, 0.165]}

object:                      # the carried box; its pose here is its target (on the crate's floor)
  center_W_m: [0.0, 0.0, 0.055]
  size_m: [0.06, 0.06, 0.08]
  mass_kg: 0.36              # nominal; the simulator randomizes 0.265-0.455 kg
  friction: 0.8

obstacles: []

grasp:                       # how the box is held, and the release's requirements
  depth_m: 0.025             # the pads 2.5 cm below its top face
  v_des_W_m_s: [0.0, 0.0, -0.1]  # end-effector velocity at the release (small, downward)
  o_des_W: [0.0, 0.0, 1.0]   # thrust direction at the release (level)

place:
  drop_m: 0.03               # the box's bottom 3 cm above the floor at the release
  tolerance_m: 0.1           # placed: its centre within 10 cm of the crate's centre (inside it)
  upright_deg: 20.0          # placed: upright
  settle_s: 1.5              # judged 1.5 s after the release

conditions:                  # platform start / end positions relative to the release point
  family: local
  start_distance_min_m: 0.8
  start_distance_max_m: 2.5
  start_azimuth_deg: 60.0
  end_distance_min_m: 0.8
  end_distance_max_m: 2.5
  end_azimuth_deg: 180.0
  height_min_m: 0.3          # the release point is 10 cm above the ground
  height_max_m: 1.3
