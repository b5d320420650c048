#include "talon/robot/end_effector.h"

namespace talon::robot {

EndEffectorKinematics::EndEffectorKinematics(const RobotParams& params)
    : flatness_(params.platform.mass_kg, params.platform.gravity_m_s2),
      p_B_D_(params.platform.p_B_D_m) {}

EndEffectorState EndEffectorKinematics::forward(const Vec3& p_b, const Vec3& v_b, const Vec3& p_D,
                                                const Vec3& v_D, const FlatState& flat) const {
  EndEffectorState s;
  s.r_B = p_B_D_ + p_D;
  s.p_W = flat.R_WB * s.r_B + p_b;
  s.v_arm_W = flat.R_WB * v_D;
  s.v_rot_W = flat.R_WB * flat.omega_B_rad_s.cross(s.r_B);
  s.v_W = v_b + s.v_arm_W + s.v_rot_W;
  return s;
}

void EndEffectorKinematics::backwardPartial(const FlatState& flat, const EndEffectorState& s,
                                            const Vec3& grad_p, const Vec3& grad_v, const Vec3& v_D,
                                            EndEffectorGradient* grad,
                                            FlatGradient* grad_flat) const {
  const Vec3 w_cross_r = flat.omega_B_rad_s.cross(s.r_B);
  // p_e = R r + p_b.
  grad->p_b = grad_p;
  Vec3 grad_r = flat.R_WB.transpose() * grad_p;
  grad_flat->R_WB += grad_p * s.r_B.transpose();
  // v_e = v_b + R v_D + R (omega x r).
  grad->v_b = grad_v;
  const Vec3 h = flat.R_WB.transpose() * grad_v;
  grad->v_D = h;
  grad_flat->R_WB += grad_v * (v_D + w_cross_r).transpose();
  grad_flat->omega_B += s.r_B.cross(h);
  grad_r += h.cross(flat.omega_B_rad_s);
  grad->p_D = grad_r;
}

EndEffectorState EndEffectorKinematics::evaluate(const Vec3& p_b, const Vec3& v_b, const Vec3& a_b,
                                                 const Vec3& j_b, const Vec3& p_D,
                                                 const Vec3& v_D) const {
  return forward(p_b, v_b, p_D, v_D, flatness_.forward(a_b, j_b));
}

EndEffectorGradient EndEffectorKinematics::gradient(const Vec3& p_b, const Vec3& v_b,
                                                    const Vec3& a_b, const Vec3& j_b,
                                                    const Vec3& p_D, const Vec3& v_D,
                                                    const Vec3& grad_p, const Vec3& grad_v) const {
  const FlatState flat = flatness_.forward(a_b, j_b);
  const EndEffectorState s = forward(p_b, v_b, p_D, v_D, flat);
  EndEffectorGradient grad;
  FlatGradient grad_flat;
  backwardPartial(flat, s, grad_p, grad_v, v_D, &grad, &grad_flat);
  flatness_.backward(flat, grad_flat, &grad.a_b, &grad.j_b);
  return grad;
}

}  // namespace talon::robot
