# The default grasp scene: a 0.6 x 0.6 m table (0.75 m high) with a 6 x 6 x 8 cm box on it.
# World frame: z up, metres. The local frame of the conditions is this frame translated to the
# desired grasp point; the approach is along +x.
name: grasp
ground_z_m: 0.0

tables:
  - name: table
    type: box
    center_W_m: [0.0, 0.0, 0.375]
    size_m: [0.6, 0.6, 0.75]

object:                      # a free box resting on the table
  center_W_m: [0.0, 0.0, 0.79]
  size_m: [0.06, 0.06, 0.08]
  mass_kg: 0.36              # nominal; the simulator randomizes 0.265-0.455 kg
  friction: 0.8

obstacles: []                # boxes, vertical cylinders or spheres, e.g.
                             # - {type: cylinder, center_W_m: [1.0, 0.8, 1.0], radius_m: 0.1, height_m: 2.0}

grasp:
  depth_m: 0.025             # grasp point = object top-face centre minus this depth
  v_des_W_m_s: [0.0, 0.0, -0.1]  # desired end-effector velocity at the grasp (small, downward)
  o_des_W: [0.0, 0.0, 1.0]   # desired thrust direction at the grasp (level)

conditions:                  # platform start / end positions relative to the grasp point
  family: local              # the local range a grasp mission meets (scene.h, ConditionRanges)
  start_distance_min_m: 0.8  # start: horizontal distance behind the grasp point
  start_distance_max_m: 2.5
  start_azimuth_deg: 60.0    # within +-60 deg of the approach direction
  end_distance_min_m: 0.8    # end: horizontal distance from the grasp point
  end_distance_max_m: 2.5
  end_azimuth_deg: 180.0     # any direction, turning back after the pickup included
  height_min_m: -0.4         # both: height relative to the grasp point
  height_max_m: 1.0
