# Talon whole-body optimizer (eq:aerial_grasping_problem). Units are in the keys and the
# comments; weights multiply a C^2 hinge of each violation integrated over time.
# `talon config show optimizer` lists every field with its unit and range; the calibration
# section is written by `talon calibrate --write` (see docs/RESULTS.md).
pieces: 6  # M, MINCO pieces (M - 1 whole-body waypoints); [2, 32]
grasp_waypoint: 3  # 1-based grasp waypoint g, t_g = T_1 + ... + T_g, <= pieces - 1; >= 1
samples_per_piece: 24  # N, penalty samples per piece; [2, 256]
energy_weight: 1  # weight of the jerk energy; >= 0
time_weight: 100  # [1/s] rho, weight of the total duration; >= 0
hinge_smoothing: 0.01  # mu of the C^2 hinge [violation units]; > 0
weights:  # sampled penalty weights
  speed: 1000  # on ||v_b||^2 - v_max^2 [m^2/s^2]; >= 0
  thrust: 1000  # on n - n_max and n_min - n [m/s^2]; >= 0
  tilt: 10000  # on cos(tilt_max) - z_B,z [-]; >= 0
  body_rate: 1000  # on omega_x^2 + omega_y^2 - omega_max^2 [rad^2/s^2]; >= 0
  arm_feasibility: 10000  # on the delta discriminant [-] and joint-limit [rad] margins; >= 0
  servo_rate: 1000  # on thetadot_i^2 - thetadot_max^2; >= 0
  platform_collision: 100000  # on (r_platform + margin) - distance [m]; >= 0
  arm_collision: 100000  # on (r_arm + margin) - distance of the arm midpoint [m]; >= 0
  ground: 100000  # on the ground clearance of platform and end effector [m]; >= 0
  ee_penetration: 100000  # on the end effector into the table or deeper than the grasp into the object [m]; >= 0
grasp_position_weight: 100000  # [1/m^2] lambda_e; >= 0
grasp_velocity_weight: 1000  # [s^2/m^2] lambda_v; >= 0
grasp_orientation_weight: 30  # [s^4/m^2] lambda_o; >= 0
objective_level: 3  # which progressive objective J^(0)..J^(3); [0, 3]
arm_collision_radius_m: 0.05  # [m] clearance radius around the arm midpoint; >= 0
pad_margin_m: 0.027  # [m] clearance the optimizer keeps between the open finger pads and the tables and obstacles (beyond the platform's tracking error on the approach, docs/DECISIONS.md); >= 0
liftoff_margin_m: 0.02  # [m] after t_g the carried object's bottom clears the table tops by this ...; >= 0
liftoff_distance_m: 0.1  # [m] ... reached linearly over this horizontal travel of the grasp point from the grasp; > 0
object_tolerance_m: 0.005  # [m] extra depth into the object allowed beyond the grasp depth; >= 0
duration_scale_s: 1  # [s] T(0) of the duration map; > 0
max_duration_s: 60  # [s] longest total duration accepted from an initial guess or a trajectory file; (0, 600]
max_waypoint_m: 1000  # [m] largest |coordinate| of a waypoint accepted from an initial guess; (0, 1000000]
gate:  # the gate task's terms
  position_weight: 100000  # [1/m^2] on the platform's distance to its crossing point at t_g; >= 0
  orientation_weight: 30  # [s^4/m^2] on ||f - ||f|| z_G||^2 at t_g, f the thrust per unit mass, z_G the short axis; >= 0
  clearance_weight: 100000  # [1/m] on (radius + margin) - distance of each collision sphere to each bar [m]; >= 0
  margin_m: 0.015  # [m] clearance the optimizer keeps from the bars (the opening leaves 4 cm on each side); >= 0
basket:  # the throw task's terms
  landing_weight: 100000  # [1/m^2] on the horizontal distance of the ball's rim-plane crossing to the aim; >= 0
  entry_weight: 1000  # [s^2/m^2] on tan(entry angle min) |v_xy| - |v_z| at the rim plane, when positive; >= 0
  clearance_weight: 100000  # [1/m] on (radius + margin) - distance of each collision sphere to the basket [m]; >= 0
  margin_m: 0.03  # [m] clearance the optimizer keeps from the basket; >= 0
lbfgs:  # solver parameters
  memory: 16  # number of correction pairs; [3, 64]
  max_iterations: 60  # tau_iter, the iteration limit of one call (plan, deployment, Online Evolution, labels, evaluations); >= 1
  offline_max_iterations: 400  # iteration limit of the offline dataset (heuristic -> optimizer, no time limit); >= 1
  g_epsilon: 1e-05  # converged when ||g|| <= g_epsilon * max(1, ||x||); > 0
  past: 3  # window of the relative-decrease test (0 = off); >= 0
  delta: 0.0001  # converged when J fell by less than this (relative) over `past` iterations; >= 0
  max_linesearch: 60  # line-search trials per iteration; >= 1
  max_solve_s: 20  # [s] wall-time budget of one solve; when it runs out the best point is returned (status time_budget); (0, 3600]
calibration:  # the pass test
  test: "penalties"  # what tau_J bounds: objective (J) or penalties (J minus jerk energy and rho T)
  tau_J: 24.5  # a trajectory passes when its tested quantity <= tau_J; > 0, required
  method: "tau_J maximizes the agreement of (J minus jerk energy and rho T <= tau_J) with the 1 ms usable check over 900 runs: heuristic-initialized runs on 300 conditions (seed 1000) and 2 perturbed heuristic runs per condition (sigma 0.15 m on platform waypoints, 0.2 sigma on the arm, 30 % log-normal on durations)."  # how tau_J was chosen
  agreement_all_runs: 0.9111  # agreement of (J <= tau_J) with the usable check over all calibration runs; [0, 1]
  agreement_heuristic_runs: 0.9033  # the same over the unperturbed heuristic runs; [0, 1]
  command: "talon calibrate --task moving --conditions 300 --seed 1000 --perturbed 2 --sigma 0.15 --test penalties --write"  # the command that produced it
  date: "2026-12-18"  # when (UTC)
