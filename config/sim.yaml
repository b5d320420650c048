# Talon closed-loop simulator (MuJoCo). SI units; `talon config show sim` documents every field.
timestep_s: 0.003            # physics step (Euler, Newton solver, dense Jacobian); labels agree with a 0.5 ms step in 99.4 % (docs/BENCHMARKS.md)
solver_iterations: 30        # Newton iteration limit (it converges in a few; 5-30 cost the same)
solver_tolerance: 1.0e-8
reference_rate_hz: 100.0     # the trajectory is sampled at this rate (linear interpolation between samples)
settle_s: 0.3                # hover at the start before the trajectory (servos reach home)
hover_after_s: 0.5           # hover at the end: "complete" is judged after it
max_reference_s: 60.0        # longest reference a rollout accepts [s]
max_wall_s: 120.0            # wall-time budget of one rollout [s]; then it ends as time_budget

gains:                       # cascaded geometric controller
  position: [12.0, 12.0, 16.0]   # 1/s^2
  velocity: [7.0, 7.0, 9.0]      # 1/s
  integral: [1.5, 1.5, 3.0]      # 1/s^3 (payload and model error)
  integral_limit_m_s2: 0.6       # bound of the integral term [m/s^2]
  attitude: [12.0, 12.0, 6.0]    # attitude error -> body-rate command, 1/s
  rate: [20.0, 20.0, 10.0]       # body-rate error -> angular acceleration, 1/s

servo_kp_nm_rad: 6.0         # delta servos: PD position control, torque limited by the robot file
servo_kd_nm_s_rad: 0.05
gripper_servo_no_load_rpm: 103.0  # XL330-M288-T at 5 V: pads close at ~0.16 m/s with the 15 mm pinion
gripper_servo_stall_torque_nm: 0.52  # ROBOTIS XL330-M288-T stall torque at 5 V (e-manual)
gripper_pinion_radius_m: 0.015  # rack and pinion driving both fingers
gripper_torque_fraction: 0.3    # current limit: 30 % of stall for continuous duty -> 10.4 N squeeze

object_mass_min_kg: 0.265    # per-scene randomization (from the scene seed)
object_mass_max_kg: 0.455
friction_min: 0.6
friction_max: 1.0
perception: mocap            # object pose error: mocap (+-3 mm, +-3 deg: the paper's motion capture)
                             # or vision (+-1.5 cm, +-15 deg, robustness studies)
object_width_min_m: 0.05     # box width and depth, uniform (the height stays the scene's)
object_width_max_m: 0.07

contact_window_before_s: 0.15  # contact = both fingers on the object within [t_g - before, t_g + after]
contact_window_after_s: 0.4
lift_height_m: 0.005         # lift = object raised 5 mm off its support while held by both pads
                             # (complete = still held by both pads at the end, clear of the scene,
                             # no robot collision, pad hit, crash or pressing)
table_force_filter_s: 0.05   # the pressing force is averaged over this (contact-solver spikes excluded)
table_force_limit_n: 30.0    # object-table force above this: pressed in by more than friction can (2 x 1.0 x 10.4 N + 4.5 N weight = 25 N)
crash_tilt_deg: 75.0
