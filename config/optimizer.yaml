# Talon whole-body optimizer (eq:aerial_grasping_problem). Units are in the keys; weights
# multiply a C^2 hinge of each violation integrated over time. `talon config show optimizer`
# documents every field with its unit and range.

pieces: 6                    # M: MINCO pieces (5 intermediate whole-body waypoints)
grasp_waypoint: 3            # t_g = T_1 + T_2 + T_3
samples_per_piece: 16        # N: penalty samples per piece (trapezoidal)
energy_weight: 1.0           # jerk energy
time_weight: 100.0           # rho [1/s]
hinge_smoothing: 0.01        # mu of the C^2 hinge

weights:
  speed: 1.0e3
  thrust: 1.0e3
  tilt: 1.0e4
  body_rate: 1.0e3
  arm_feasibility: 1.0e4
  servo_rate: 1.0e3
  platform_collision: 1.0e5
  arm_collision: 1.0e5
  ground: 1.0e5
  ee_penetration: 1.0e5

grasp_position_weight: 1.0e5     # lambda_e [1/m^2]
grasp_velocity_weight: 1.0e3     # lambda_v [s^2/m^2]
grasp_orientation_weight: 30.0   # lambda_o [s^4/m^2]
objective_level: 3               # 0..3: the progressive objectives J^(0)..J^(3)

arm_collision_radius_m: 0.05     # clearance radius around the arm midpoint
finger_clearance_m: 0.03         # fingertips below the end-effector point (kept above tables)
object_tolerance_m: 0.005        # extra depth into the object allowed beyond the grasp depth
duration_scale_s: 1.0            # T(0) of the duration map

lbfgs:
  memory: 16
  max_iterations: 400
  g_epsilon: 1.0e-5              # ||g|| <= g_epsilon * ||x||
  past: 3
  delta: 1.0e-4                  # relative decrease over `past` iterations
  max_linesearch: 60

calibration:                     # written by `talon calibrate --write`; see docs/RESULTS.md
  tau_J: 527.5
  method: >-
    tau_J maximizes the agreement of (J <= tau_J) with the 1 ms usable check over 900 runs:
    heuristic-initialized runs on 300 conditions (seed 1000) and 2 perturbed heuristic runs per
    condition (sigma 0.15 m on platform waypoints, 0.2 sigma on the arm, 30 % log-normal on
    durations).
  agreement_all_runs: 0.9967
  agreement_heuristic_runs: 1.0000
  command: talon calibrate --conditions 300 --seed 1000 --perturbed 2 --write
  date: 2026-12-13
