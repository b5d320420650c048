# The default table and box among four tree trunks (0.12 m thick, 3 m tall) and a low wall:
# the heuristic's search has to route around them in 3-D and the sampler rejects conditions
# that start or end inside them. Local range as in grasp.yaml.
name: clutter
ground_z_m: 0.0

tables:
  - name: table
    type: box
    center_W_m: [0.0, 0.0, 0.375]
    size_m: [0.6, 0.6, 0.75]

object:
  center_W_m: [0.0, 0.0, 0.79]
  size_m: [0.06, 0.06, 0.08]
  mass_kg: 0.36
  friction: 0.8

obstacles:
  - {name: trunk_1, type: cylinder, center_W_m: [-1.0, 0.55, 1.5], radius_m: 0.06, height_m: 3.0}
  - {name: trunk_2, type: cylinder, center_W_m: [-0.85, -0.8, 1.5], radius_m: 0.06, height_m: 3.0}
  - {name: trunk_3, type: cylinder, center_W_m: [0.9, 0.75, 1.5], radius_m: 0.06, height_m: 3.0}
  - {name: trunk_4, type: cylinder, center_W_m: [1.15, -0.5, 1.5], radius_m: 0.06, height_m: 3.0}
  - {name: wall, type: box, center_W_m: [0.1, 1.3, 0.3], size_m: [1.8, 0.15, 0.6]}

grasp:
  depth_m: 0.025
  v_des_W_m_s: [0.0, 0.0, -0.1]
  o_des_W: [0.0, 0.0, 1.0]

conditions:
  family: local
  start_distance_min_m: 0.8
  start_distance_max_m: 2.5
  start_azimuth_deg: 60.0
  end_distance_min_m: 0.8
  end_distance_max_m: 2.5
  end_azimuth_deg: 180.0
  height_min_m: -0.4
  height_max_m: 1.0
