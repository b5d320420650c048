# Collect the Boxes (the paper's real-world validation): four source tables, four trees and one
# collection box; four boxes of 265.2, 298.2, 421.6 and 454.6 g, each grasped from its table
# and placed in the shared box; eight legs in one continuous flight. The paper's figure gives
# the kinds and counts, not the layout: ours places the tables in two rows 3 m apart, the
# collection box between them on the ground and the trees beside the flight lanes. Every leg
# is approached along +x (the priors' local frame holds yaw 0).
# World frame: z up, metres.
name: collect-the-boxes
ground_z_m: 0.0
start_W_m: [-1.6, 0.6, 1.3]        # hovering, before the first leg

tables:
  - {name: table_a, type: box, center_W_m: [0.0, 1.5, 0.375], size_m: [0.6, 0.6, 0.75]}
  - {name: table_b, type: box, center_W_m: [0.0, -1.5, 0.375], size_m: [0.6, 0.6, 0.75]}
  - {name: table_c, type: box, center_W_m: [3.0, 1.5, 0.375], size_m: [0.6, 0.6, 0.75]}
  - {name: table_d, type: box, center_W_m: [3.0, -1.5, 0.375], size_m: [0.6, 0.6, 0.75]}
  # the collection box: 0.40 m inside, 15 cm walls above a 1.5 cm floor (config/scenes/place.yaml)
  - {name: crate_floor, type: box, center_W_m: [1.5, 0.0, 0.0075], size_m: [0.43, 0.43, 0.015]}
  - {name: crate_wall_px, type: box, center_W_m: [1.7075, 0.0, 0.0825], size_m: [0.015, 0.43, 0.165]}
  - {name: crate_wall_nx, type: box, center_W_m: [1.2925, 0.0, 0.0825], size_m: [0.015, 0.43, 0.165]}
  - {name: crate_wall_py, type: box, center_W_m: [1.5, 0.2075, 0.0825], size_m: [0.40, 0.015, 0.165]}
  - {name: crate_wall_ny, type: box, center_W_m: [1.5, -0.2075, 0.0825], size_m: [0.40, 0.015, 0.165]}

obstacles:                          # trees: vertical cylinders
  - {name: tree_1, type: cylinder, center_W_m: [1.5, 1.5, 1.25], radius_m: 0.12, height_m: 2.5}
  - {name: tree_2, type: cylinder, center_W_m: [1.5, -1.5, 1.25], radius_m: 0.12, height_m: 2.5}
  - {name: tree_3, type: cylinder, center_W_m: [-1.5, 2.6, 1.25], radius_m: 0.12, height_m: 2.5}
  - {name: tree_4, type: cylinder, center_W_m: [4.5, -2.6, 1.25], radius_m: 0.12, height_m: 2.5}

objects:                            # 6 x 6 x 8 cm boxes at their tables' centres
  - {name: box_1, on: table_a, size_m: [0.06, 0.06, 0.08], mass_kg: 0.2652}
  - {name: box_2, on: table_b, size_m: [0.06, 0.06, 0.08], mass_kg: 0.2982}
  - {name: box_3, on: table_c, size_m: [0.06, 0.06, 0.08], mass_kg: 0.4216}
  - {name: box_4, on: table_d, size_m: [0.06, 0.06, 0.08], mass_kg: 0.4546}

legs:                               # each box into its own quarter of the collection box
  - {grasp: box_1}
  - {place: box_1, on: crate_floor, offset_m: [-0.09, 0.09]}
  - {grasp: box_2}
  - {place: box_2, on: crate_floor, offset_m: [-0.09, -0.09]}
  - {grasp: box_3}
  - {place: box_3, on: crate_floor, offset_m: [0.09, 0.09]}
  - {grasp: box_4}
  - {place: box_4, on: crate_floor, offset_m: [0.09, -0.09]}
