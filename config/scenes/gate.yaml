# The Tilted Gate (the paper's Discussion, cross-task study): the platform crosses a narrow gate
# whose roll and pitch vary per condition. The opening is 4 cm wider on each side than the
# platform with its rotors seen along the crossing (0.41 m), and 4 cm taller on each side than
# the platform with its arm folded at home (from the rotor tops to the finger tips, 0.24 m), so
# the platform must align its thrust axis with the gate's short axis at the crossing. The gate
# hangs free (no posts); nothing else is in the scene. World frame: z up, metres. The local
# frame of the conditions is this frame translated to the gate's centre.
name: gate
task: gate
ground_z_m: 0.0

tables: []
obstacles: []

gate:
  center_W_m: [0.0, 0.0, 1.5]
  opening_width_m: 0.5         # along y_G, the long axis
  opening_height_m: 0.32       # along z_G, the short axis
  bar_width_m: 0.04            # bar section in the gate plane
  bar_depth_m: 0.04            # bar section along the crossing direction x_G
  roll_min_deg: -30.0          # roll about the crossing direction
  roll_max_deg: 30.0
  pitch_min_deg: -15.0         # pitch about y (the gate leans forward or back)
  pitch_max_deg: 15.0

conditions:                    # start before the gate, end beyond it (local frame)
  family: through
  start_min_m: [-2.5, -0.8, -0.6]
  start_max_m: [-1.2, 0.8, 0.6]
  end_min_m: [1.2, -0.8, -0.6]
  end_max_m: [2.5, 0.8, 0.6]
