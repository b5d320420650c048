# Talon closed-loop simulator (MuJoCo). SI units; `talon config show sim` documents every field.
timestep_s: 0.002            # physics step (Euler, Newton solver, dense Jacobian)
solver_iterations: 30        # Newton iteration limit (it converges in a few; 5-30 cost the same)
solver_tolerance: 1.0e-8
reference_rate_hz: 100.0     # the trajectory is sampled at this rate (linear interpolation between samples)
settle_s: 0.6                # hover at the start before the trajectory (servos reach home)
hover_after_s: 1.0           # hover at the end: "complete" is judged after it

gains:                       # cascaded geometric controller
  position: [12.0, 12.0, 16.0]   # 1/s^2
  velocity: [7.0, 7.0, 9.0]      # 1/s
  integral: [1.5, 1.5, 3.0]      # 1/s^3 (payload and model error)
  integral_limit_m_s: 0.6        # bound of the integral term [m/s^2]
  attitude: [12.0, 12.0, 6.0]    # attitude error -> body-rate command, 1/s
  rate: [20.0, 20.0, 10.0]       # body-rate error -> angular acceleration, 1/s

servo_kp_nm_rad: 6.0         # delta servos: PD position control, torque limited by the robot file
servo_kd_nm_s_rad: 0.05
gripper_lead_s: 0.06         # the gripper closes this long before t_g
gripper_force_n: 4.0         # finger squeeze force limit (small servo gripper; see docs/RESULTS.md)
gripper_open_m: 0.055        # finger pad position from the centre when open
finger_half_height_m: 0.02   # pads span [ee - 2 h + 1 cm, ee + 1 cm] vertically

object_mass_min_kg: 0.265    # per-scene randomization (from the scene seed)
object_mass_max_kg: 0.455
friction_min: 0.6
friction_max: 1.0
placement_offset_m: 0.004

contact_window_before_s: 0.15  # contact = both fingers on the object within [t_g - before, t_g + after]
contact_window_after_s: 0.4
lift_height_m: 0.01          # lift = object raised this far while held
crash_tilt_deg: 75.0
