# The default table and box with the earlier straight-through condition family ("through"):
# start 1-2 m behind the object, end 1-2 m beyond it, both 0.2-0.8 m above the grasp point,
# +-0.6 m sideways. Kept for comparison with the default local range (config/scenes/grasp.yaml).
name: through
ground_z_m: 0.0

tables:
  - name: table
    type: box
    center_W_m: [0.0, 0.0, 0.375]
    size_m: [0.6, 0.6, 0.75]

object:
  center_W_m: [0.0, 0.0, 0.79]
  size_m: [0.06, 0.06, 0.08]
  mass_kg: 0.36
  friction: 0.8

obstacles: []

grasp:
  depth_m: 0.025
  v_des_W_m_s: [0.0, 0.0, -0.1]
  o_des_W: [0.0, 0.0, 1.0]

conditions:
  family: through
  start_min_m: [-2.0, -0.6, 0.2]
  start_max_m: [-1.0, 0.6, 0.8]
  end_min_m: [1.0, -0.6, 0.2]
  end_max_m: [2.0, 0.6, 0.8]
