# Cycle Grasp (the paper's real-world validation): four tables and two objects; in each of six
# cycles an object is moved from an occupied table to a randomly selected empty one (the
# cycles are drawn from cycles.seed), twelve legs in one continuous flight. The paper gives the
# counts, not the layout or the masses: ours places the tables at the corners of a 1.4 x 1.3 m
# rectangle and uses two 6 x 6 x 8 cm boxes inside the simulator's mass range. Every leg is
# approached along +x (the priors' local frame holds yaw 0), so a move to a table behind the
# last one turns back: the rectangle is small enough that every move stays inside the range
# the priors learned (a leg's end at most 2.5 m from its key point; loadMission checks it).
# World frame: z up, metres.
name: cycle-grasp
ground_z_m: 0.0
start_W_m: [-1.5, 0.3, 1.3]

tables:
  - {name: table_1, type: box, center_W_m: [0.0, 0.65, 0.375], size_m: [0.6, 0.6, 0.75]}
  - {name: table_2, type: box, center_W_m: [0.0, -0.65, 0.375], size_m: [0.6, 0.6, 0.75]}
  - {name: table_3, type: box, center_W_m: [1.4, 0.65, 0.375], size_m: [0.6, 0.6, 0.75]}
  - {name: table_4, type: box, center_W_m: [1.4, -0.65, 0.375], size_m: [0.6, 0.6, 0.75]}

obstacles: []

objects:
  - {name: box_1, on: table_1, size_m: [0.06, 0.06, 0.08], mass_kg: 0.30}
  - {name: box_2, on: table_4, size_m: [0.06, 0.06, 0.08], mass_kg: 0.40}

cycles:                  # instead of listed legs: each cycle a grasp and a place
  count: 6
  seed: 24
  tables: [{name: table_1}, {name: table_2}, {name: table_3}, {name: table_4}]
