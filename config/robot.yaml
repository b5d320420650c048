# Talon default robot: a quadrotor with a 3-DoF rotary delta arm and a two-finger gripper.
# SI units; every key names its unit. Angles in this file are degrees (keys end in _deg).
# Figures from the paper's authors' base planner and common quadrotor models.

platform:
  mass_kg: 1.8                     # total mass, platform + battery + arm + gripper, lumped for planning
  gravity_m_s2: 9.81               # gravity magnitude
  inertia_diag_kg_m2: [0.015, 0.015, 0.028]  # body inertia diagonal (simulator)
  p_B_D_m: [0.0, 0.0, -0.04]       # delta-frame origin in the body frame (F_D is 4 cm below F_B)
  collision_radius_m: 0.22         # platform collision sphere radius (planning; see docs/DECISIONS.md)

rotors:
  arm_length_m: 0.2                # rotor distance from the body centre (X configuration)
  thrust_min_n: 0.0                # per-rotor thrust range
  thrust_max_n: 12.0
  thrust_coeff: 1.2e-5             # k_f in f = k_f * w^2, N s^2 / rad^2
  motor_time_constant_s: 0.03      # first-order motor lag
  yaw_moment_ratio_m: 0.016        # rotor drag torque / thrust

delta:
  base_radius_m: 0.08              # shoulder-joint circle radius R_b
  effector_radius_m: 0.025         # forearm attachment circle on the end plate r_e
  upper_arm_m: 0.10                # upper-arm length L_a
  forearm_m: 0.16                  # forearm length L_f
  joint_min_deg: -45.0             # joint limits; 0 = upper arm horizontal, positive = downward
  joint_max_deg: 95.0
  servo_speed_max_rad_s: 5.0       # servo speed limit (DYNAMIXEL XL430 class)
  servo_torque_max_nm: 1.4         # servo stall torque (XL430 class)
  tool_z_m: -0.05                  # grasp point (between the finger pads) 5 cm below the end plate;
                                   # the arm's end-effector point is the grasp point
  fingertip_below_grasp_m: 0.02    # the finger pads reach 2 cm below the grasp point
  home_D_m: [0.0, 0.0, -0.15]      # end-effector home position in F_D (start and end of every trajectory)
  grasp_extension_m: -0.25         # end-effector z in F_D at the grasp

gripper:                           # two box pads closing along y_D (planner, inspection and MJCF)
  open_m: 0.055                    # pad centre from the grasp point when open
  pad_half_length_m: 0.015         # pad half-extent along x_D (the approach)
  pad_half_thickness_m: 0.004      # pad half-extent along y_D: the open pads span +-5.9 cm
  pad_top_below_plate_m: 0.006     # pad top below the end plate

limits:                            # planning limits (the optimizer's constraints)
  speed_max_m_s: 5.0               # platform speed
  thrust_acc_min_m_s2: 3.0         # bounds on ||a + g e3||
  thrust_acc_max_m_s2: 15.0
  tilt_max_deg: 45.0               # angle between z_B and world z
  body_rate_xy_max_rad_s: 3.0      # roll/pitch body rate
  servo_rate_max_rad_s: 5.0        # delta joint rate
  collision_margin_m: 0.03         # clearance kept from tables, objects and obstacles
