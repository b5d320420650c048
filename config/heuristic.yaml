# Talon heuristic initializer (eq:heuristic_initialization): A* on a voxel grid, shortcut,
# box corridor, trapezoidal time allocation. `talon config show heuristic` documents each field.
grid_resolution_m: 0.1       # voxel size of the path search [m]
bounds_margin_m: 0.6         # search box = bounding box of the key points + this [m]
speed_m_s: 1.5               # cruise speed of the trapezoidal profile [m/s]
acceleration_m_s2: 2.0       # acceleration of the trapezoidal profile [m/s^2]
max_expansions: 200000       # A* expansion budget per search
gate_approach_m: 0.6         # gate task: the path runs straight along the gate's normal from
                             # this far before the crossing point to this far after it
throw_height_m: 0.9          # throw task: the ball is released this high above the basket's aim,
throw_distance_m: 0.45       # ... this far before it horizontally, flying from the start towards it
throw_approach_m: 0.5        # throw task: straight through the release point from this far
                             # before to this far after it
