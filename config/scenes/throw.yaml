# The Throw (the paper's Discussion, cross-task study): the platform carries a ball in its
# gripper and releases it at t_g so that it flies into a basket standing on the ground; the
# basket's position varies per condition (entries 7 and 8 of c: its x and y offsets). The ball
# is a tennis ball's size and mass (6.6 cm, 58 g) with a bouncy contact on the basket (damping
# ratio 0.1; restitution 0.44 measured off the floor, tests/sim/throw_simulator_test.cc), so it
# can bounce out of a basket it entered: entry and retention are the simulator's events, not
# the objective's.
# World frame: z up, metres. The local frame of the conditions is this frame translated to the
# basket's bottom centre at zero offset.
name: throw
task: throw
ground_z_m: 0.0

tables: []
obstacles: []

basket:
  center_W_m: [0.0, 0.0, 0.0]  # bottom centre at zero offset (on the ground)
  inner_m: 0.40                # inner width and depth (a waste-paper bin)
  wall_height_m: 0.30          # above the floor plate
  wall_m: 0.012                # wall and floor thickness
  offset_max_m: 0.3            # the condition's x and y offsets within +- this
  ball_radius_m: 0.033
  ball_mass_kg: 0.058
  ball_friction: 0.8
  ball_damping_ratio: 0.1      # of its contacts with the basket (0.73 for a lone spring-damper;
                               # 0.44 measured off the floor plate, which it sinks through)
  entry_angle_min_deg: 45.0    # the planner: descend at least this steeply through the rim plane
  retention_after_s: 2.0       # retention is judged this long after the release

conditions:                    # start before the basket, end beyond it (local frame)
  family: through
  start_min_m: [-3.0, -1.0, 1.2]
  start_max_m: [-2.0, 1.0, 1.8]
  end_min_m: [1.0, -1.0, 1.2]
  end_max_m: [2.0, 1.0, 1.8]
