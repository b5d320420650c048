#include "talon/opt/problem.h"

#include <cmath>
#include <limits>

#include "talon/core/error.h"

namespace talon::opt {

const char* termName(Term term) {
  switch (term) {
    case Term::kEnergy:
      return "energy";
    case Term::kTime:
      return "time";
    case Term::kSpeed:
      return "speed";
    case Term::kThrust:
      return "thrust";
    case Term::kTilt:
      return "tilt";
    case Term::kBodyRate:
      return "body_rate";
    case Term::kArmFeasibility:
      return "arm_feasibility";
    case Term::kServoRate:
      return "servo_rate";
    case Term::kPlatformCollision:
      return "platform_collision";
    case Term::kArmCollision:
      return "arm_collision";
    case Term::kGround:
      return "ground";
    case Term::kEePenetration:
      return "ee_penetration";
    case Term::kGraspPosition:
      return "grasp_position";
    case Term::kGraspVelocity:
      return "grasp_velocity";
    case Term::kGraspOrientation:
      return "grasp_orientation";
    case Term::kGraspLearned:
      return "grasp_learned";
    case Term::kSupport:
      return "support";
    case Term::kCount:
      break;
  }
  return "?";
}

double smoothHinge(double x, double mu, double* slope) {
  if (x <= 0.0) {
    *slope = 0.0;
    return 0.0;
  }
  if (x < mu) {
    const double r = x / mu;
    *slope = (3.0 * r * r - 2.0 * r * r * r);
    return x * r * r * (1.0 - 0.5 * r);
  }
  *slope = 1.0;
  return x - 0.5 * mu;
}

WholeBodyProblem::WholeBodyProblem(const robot::RobotParams& robot, const scene::Scene& scene,
                                   const OptimizerSettings& settings)
    : robot_(robot),
      scene_(scene),
      settings_(settings),
      delta_(robot.delta),
      ee_(robot),
      duration_map_(settings.duration_scale_s),
      grasp_point_W_(scene.graspPoint()),
      object_(scene.objectPrimitive()),
      carried_clearance_m_(scene.object.size_m.z() - scene.grasp.depth_m),
      cos_tilt_max_(std::cos(robot.limits.tilt_max_rad)) {
  settings_.validate();
  obstacles_ = scene.tables;
  obstacles_.insert(obstacles_.end(), scene.obstacles.begin(), scene.obstacles.end());
  const int m = settings_.pieces;
  waypoints_.resize(6, m - 1);
  durations_.resize(m);
  grad_c_.resize(6 * m, 6);
  grad_T_.resize(m);
  setEndpoints(Vec3::Zero(), Vec3::UnitX());
}

void WholeBodyProblem::setEndpoints(const Vec3& start_W, const Vec3& end_W) {
  start_W_ = start_W;
  end_W_ = end_W;
  Mat63 head = Mat63::Zero(), tail = Mat63::Zero();
  head.col(0) << start_W, robot_.delta.home_D_m;
  tail.col(0) << end_W, robot_.delta.home_D_m;
  minco_.reset(head, tail, settings_.pieces);
}

void WholeBodyProblem::setCondition(const scene::Condition& condition) {
  setEndpoints(scene_.localToWorld(condition.start_local_m),
               scene_.localToWorld(condition.end_local_m));
}

VecX WholeBodyProblem::variablesFromZ(const VecX& z) const {
  const int m = settings_.pieces;
  TALON_DEMAND(z.size() == numVariables(), "z has the wrong size");
  VecX x = z;
  for (int i = 0; i < m; ++i)
    x[6 * (m - 1) + i] = duration_map_.toTau(z[6 * (m - 1) + i]);
  return x;
}

VecX WholeBodyProblem::zFromVariables(const VecX& x) const {
  const int m = settings_.pieces;
  TALON_DEMAND(x.size() == numVariables(), "x has the wrong size");
  VecX z = x;
  for (int i = 0; i < m; ++i)
    z[6 * (m - 1) + i] = duration_map_.toDuration(x[6 * (m - 1) + i]);
  return z;
}

void WholeBodyProblem::buildTrajectory(const VecX& z, traj::MincoS3* minco) const {
  const int m = settings_.pieces;
  Mat63 head = Mat63::Zero(), tail = Mat63::Zero();
  head.col(0) << start_W_, robot_.delta.home_D_m;
  tail.col(0) << end_W_, robot_.delta.home_D_m;
  minco->reset(head, tail, m);
  minco->generate(Eigen::Map<const Mat6X>(z.data(), 6, m - 1), z.tail(m));
}

double WholeBodyProblem::graspTime(const VecX& z) const {
  return settings_.layout().graspTime(z);
}

GraspState WholeBodyProblem::graspState(const traj::MincoS3& minco) const {
  GraspState g;
  const int piece = settings_.grasp_waypoint - 1;
  const double t = minco.durations()[piece];
  g.t_g_s = minco.durations().head(settings_.grasp_waypoint).sum();
  const Vec6 p = minco.pieceDerivative(piece, t, 0), v = minco.pieceDerivative(piece, t, 1);
  const Vec6 a = minco.pieceDerivative(piece, t, 2), j = minco.pieceDerivative(piece, t, 3);
  g.p_b = p.head<3>();
  g.p_D = p.tail<3>();
  g.v_b = v.head<3>();
  g.v_D = v.tail<3>();
  g.a_b = a.head<3>();
  g.j_b = j.head<3>();
  g.flat = ee_.flatness().forward(g.a_b, g.j_b);
  g.ee = ee_.forward(g.p_b, g.v_b, g.p_D, g.v_D, g.flat);
  return g;
}

double WholeBodyProblem::penalize(Term term, double lambda, double violation, double weight,
                                  double* cost) {
  if (!(violation > 0.0) || lambda == 0.0) return 0.0;
  double slope = 0.0;
  const double h = smoothHinge(violation, settings_.hinge_smoothing, &slope);
  const double c = weight * lambda * h;
  terms_[static_cast<int>(term)] += c;
  *cost += c;
  return weight * lambda * slope;
}

bool WholeBodyProblem::samplePenalty(const Vec6& p, const Vec6& v, const Vec6& a, const Vec6& j,
                                     double weight, bool carrying, double* cost, SampleGrad* g) {
  const PenaltyWeights& lw = settings_.weights;
  const robot::PlanningLimits& lim = robot_.limits;
  const Vec3 p_b = p.head<3>(), v_b = v.head<3>(), a_b = a.head<3>(), j_b = j.head<3>();
  const Vec3 p_D = p.tail<3>(), v_D = v.tail<3>();
  bool active = false;
  robot::FlatGradient fg;
  bool flat_active = false;

  // Platform speed.
  if (double s =
          penalize(Term::kSpeed, lw.speed,
                   v_b.squaredNorm() - lim.speed_max_m_s * lim.speed_max_m_s, weight, cost)) {
    g->v_b += 2.0 * s * v_b;
    active = true;
  }

  // Thrust, tilt and body rate through the flatness map.
  const robot::FlatState fs = ee_.flatness().forward(a_b, j_b);
  if (double s = penalize(Term::kThrust, lw.thrust, fs.thrust_acc_m_s2 - lim.thrust_acc_max_m_s2,
                          weight, cost)) {
    fg.thrust_acc += s;
    flat_active = true;
  }
  if (double s = penalize(Term::kThrust, lw.thrust, lim.thrust_acc_min_m_s2 - fs.thrust_acc_m_s2,
                          weight, cost)) {
    fg.thrust_acc -= s;
    flat_active = true;
  }
  if (double s = penalize(Term::kTilt, lw.tilt, cos_tilt_max_ - fs.z_B.z(), weight, cost)) {
    fg.z_B.z() -= s;
    flat_active = true;
  }
  const double wx = fs.omega_B_rad_s.x(), wy = fs.omega_B_rad_s.y();
  if (double s =
          penalize(Term::kBodyRate, lw.body_rate,
                   wx * wx + wy * wy - lim.body_rate_xy_max_rad_s * lim.body_rate_xy_max_rad_s,
                   weight, cost)) {
    fg.omega_B.x() += 2.0 * s * wx;
    fg.omega_B.y() += 2.0 * s * wy;
    flat_active = true;
  }

  // Delta arm: discriminant and joint-limit margins, servo rates (one IK for all).
  robot::ArmSample arm;
  delta_.analyze(p_D, v_D, &arm);
  if (lw.arm_feasibility > 0.0 && arm.margins.maxCoeff() > 0.0) {
    for (int k = 0; k < 9; ++k)
      if (double s =
              penalize(Term::kArmFeasibility, lw.arm_feasibility, arm.margins[k], weight, cost)) {
        g->p_D += s * delta_.marginGradient(arm, k);
        active = true;
      }
  }
  if (lw.servo_rate > 0.0) {
    const double max2 = lim.servo_rate_max_rad_s * lim.servo_rate_max_rad_s;
    for (int k = 0; k < 3; ++k) {
      const double rate = arm.rates_rad_s[k];
      if (double s = penalize(Term::kServoRate, lw.servo_rate, rate * rate - max2, weight, cost)) {
        Vec3 d_dp, d_dv;
        delta_.rateGradient(arm, k, &d_dp, &d_dv);
        g->p_D += 2.0 * s * rate * d_dp;
        g->v_D += 2.0 * s * rate * d_dv;
        active = true;
      }
    }
  }

  // Collision of the platform, the arm midpoint and the end effector with the scene.
  const double margin = lim.collision_margin_m;
  const double r_platform = robot_.platform.collision_radius_m;
  const Vec3 r_mid = robot_.platform.p_B_D_m + 0.5 * p_D;
  const Vec3 r_ee = robot_.platform.p_B_D_m + p_D;
  const Vec3 p_mid = fs.R_WB * r_mid + p_b;
  const Vec3 p_ee = fs.R_WB * r_ee + p_b;
  Vec3 grad_mid = Vec3::Zero(), grad_ee = Vec3::Zero();
  // Distances first; a gradient (the surface normal) only where a penalty is active.
  Vec3 n;
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    const scene::Primitive& prim = obstacles_[k];
    const bool is_table = k < scene_.tables.size();
    if (double s = penalize(Term::kPlatformCollision, lw.platform_collision,
                            r_platform + margin - prim.signedDistance(p_b), weight, cost)) {
      prim.signedDistance(p_b, &n);
      g->p_b -= s * n;
      active = true;
    }
    if (double s = penalize(Term::kArmCollision, lw.arm_collision,
                            settings_.arm_collision_radius_m + margin - prim.signedDistance(p_mid),
                            weight, cost)) {
      prim.signedDistance(p_mid, &n);
      grad_mid -= s * n;
    }
    const double d_ee = prim.signedDistance(p_ee);
    const double s_ee =
        is_table
            ? penalize(
                  Term::kEePenetration, lw.ee_penetration,
                  (carrying ? carried_clearance_m_
                            : robot_.delta.fingertip_below_grasp_m + settings_.finger_margin_m) -
                      d_ee,
                  weight, cost)
            : penalize(Term::kArmCollision, lw.arm_collision, margin - d_ee, weight, cost);
    if (s_ee != 0.0) {
      prim.signedDistance(p_ee, &n);
      grad_ee -= s_ee * n;
    }
  }
  {
    const double allowed = -(scene_.grasp.depth_m + settings_.object_tolerance_m);
    if (double s = penalize(Term::kEePenetration, lw.ee_penetration,
                            allowed - object_.signedDistance(p_ee), weight, cost)) {
      object_.signedDistance(p_ee, &n);
      grad_ee -= s * n;
    }
  }
  const double ground = scene_.ground_z_m;
  if (double s = penalize(Term::kGround, lw.ground, ground + r_platform + margin - p_b.z(), weight,
                          cost)) {
    g->p_b.z() -= s;
    active = true;
  }
  if (double s = penalize(Term::kGround, lw.ground, ground + margin - p_ee.z(), weight, cost))
    grad_ee.z() -= s;
  if (!grad_mid.isZero(0.0) || !grad_ee.isZero(0.0)) {
    g->p_b += grad_mid + grad_ee;
    g->p_D += fs.R_WB.transpose() * (0.5 * grad_mid + grad_ee);
    fg.R_WB += grad_mid * r_mid.transpose() + grad_ee * r_ee.transpose();
    flat_active = true;
  }

  if (flat_active) {
    Vec3 ga, gj;
    ee_.flatness().backward(fs, fg, &ga, &gj);
    g->a_b += ga;
    g->j_b += gj;
    active = true;
  }
  return active;
}

double WholeBodyProblem::evaluate(const VecX& x, VecX* grad) {
  const int m = settings_.pieces;
  const int nw = 6 * (m - 1);
  terms_.fill(0.0);
  if (!x.allFinite()) {
    if (grad != nullptr) grad->setZero(x.size());
    return std::numeric_limits<double>::infinity();
  }
  waypoints_ = Eigen::Map<const Mat6X>(x.data(), 6, m - 1);
  for (int i = 0; i < m; ++i)
    durations_[i] = duration_map_.toDuration(x[nw + i]);
  minco_.generate(waypoints_, durations_);
  const MatX6& c = minco_.coefficients();

  grad_c_.setZero();
  grad_T_.setZero();
  double cost = 0.0;

  // Energy and time.
  if (settings_.energy_weight > 0.0) {
    const double e = settings_.energy_weight * minco_.energy();
    terms_[static_cast<int>(Term::kEnergy)] = e;
    cost += e;
    minco_.addEnergyGradient(&grad_c_, &grad_T_);  // into the zeroed buffers
    grad_c_ *= settings_.energy_weight;
    grad_T_ *= settings_.energy_weight;
  }
  const double time_cost = settings_.time_weight * durations_.sum();
  terms_[static_cast<int>(Term::kTime)] = time_cost;
  cost += time_cost;
  grad_T_.array() += settings_.time_weight;

  // Sampled penalties.
  const int n_samples = settings_.samples_per_piece;
  for (int i = 0; i < m; ++i) {
    const double T = durations_[i];
    const double dt = T / n_samples;
    for (int s = 0; s <= n_samples; ++s) {
      const double t = s * dt;
      const double w = (s == 0 || s == n_samples) ? 0.5 * dt : dt;
      double tp[6];
      tp[0] = 1.0;
      for (int k = 1; k < 6; ++k)
        tp[k] = tp[k - 1] * t;
      const auto c0 = c.row(6 * i), c1 = c.row(6 * i + 1), c2 = c.row(6 * i + 2);
      const auto c3 = c.row(6 * i + 3), c4 = c.row(6 * i + 4), c5 = c.row(6 * i + 5);
      const Vec6 pos =
          (c0 + c1 * tp[1] + c2 * tp[2] + c3 * tp[3] + c4 * tp[4] + c5 * tp[5]).transpose();
      const Vec6 vel =
          (c1 + 2 * c2 * tp[1] + 3 * c3 * tp[2] + 4 * c4 * tp[3] + 5 * c5 * tp[4]).transpose();
      const Vec6 acc = (2 * c2 + 6 * c3 * tp[1] + 12 * c4 * tp[2] + 20 * c5 * tp[3]).transpose();
      const Vec6 jer = (6 * c3 + 24 * c4 * tp[1] + 60 * c5 * tp[2]).transpose();
      SampleGrad g{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(),
                   Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
      double sample_cost = 0.0;
      // After t_g (pieces g+1 .. M) the gripper carries the object: its bottom must clear the
      // tables (the grasp instant itself, s == 0 of piece g+1, is where it leaves them).
      const bool carrying = i >= settings_.grasp_waypoint;
      if (!samplePenalty(pos, vel, acc, jer, w, carrying, &sample_cost, &g) && sample_cost == 0.0)
        continue;
      cost += sample_cost;
      Vec6 gp, gv, ga, gj;
      gp << g.p_b, g.p_D;
      gv << g.v_b, g.v_D;
      ga << g.a_b, Vec3::Zero();
      gj << g.j_b, Vec3::Zero();
      for (int k = 0; k < 6; ++k) {
        Vec6 row = tp[k] * gp;
        if (k >= 1) row += k * tp[k - 1] * gv;
        if (k >= 2) row += k * (k - 1) * tp[k - 2] * ga;
        if (k >= 3) row += k * (k - 1) * (k - 2) * tp[k - 3] * gj;
        grad_c_.row(6 * i + k) += row.transpose();
      }
      const Vec6 snap = (24 * c4 + 120 * c5 * tp[1]).transpose();
      // d/dT_i: the weight scales with T_i, the sample time is (s / N) T_i.
      grad_T_[i] += sample_cost / T + (static_cast<double>(s) / n_samples) *
                                          (gp.dot(vel) + gv.dot(acc) + ga.dot(jer) + gj.dot(snap));
    }
  }

  // Grasp terms: a learned grasp cost, or the prescribed terms at t_g (end of the grasp
  // waypoint's piece).
  const int level = static_cast<int>(settings_.objective_level);
  VecX grad_z_direct;
  if (grasp_cost_ != nullptr) {
    const VecX z = zFromVariables(x);
    GraspCost::Value value;
    if (grad != nullptr) {
      grad_z_direct = VecX::Zero(z.size());
      const GraspCost::Gradient g{&grad_c_, &grad_T_, &grad_z_direct};
      value = grasp_cost_->evaluate(*this, minco_, z, &g);
    } else {
      value = grasp_cost_->evaluate(*this, minco_, z, nullptr);
    }
    terms_[static_cast<int>(Term::kGraspLearned)] = value.grasp;
    terms_[static_cast<int>(Term::kSupport)] = value.support;
    cost += value.grasp + value.support;
  } else if (level >= 1) {
    const int piece = settings_.grasp_waypoint - 1;
    const double t = durations_[piece];
    const GraspState gs = graspState(minco_);
    Vec3 grad_pe = Vec3::Zero(), grad_ve = Vec3::Zero();
    const Vec3 dp = gs.ee.p_W - grasp_point_W_;
    const double jpe = settings_.grasp_position_weight * dp.squaredNorm();
    terms_[static_cast<int>(Term::kGraspPosition)] = jpe;
    cost += jpe;
    grad_pe = 2.0 * settings_.grasp_position_weight * dp;
    if (level >= 2) {
      const Vec3 dv = gs.ee.v_W - scene_.grasp.v_des_W_m_s;
      const double jve = settings_.grasp_velocity_weight * dv.squaredNorm();
      terms_[static_cast<int>(Term::kGraspVelocity)] = jve;
      cost += jve;
      grad_ve = 2.0 * settings_.grasp_velocity_weight * dv;
    }
    robot::EndEffectorGradient eg;
    robot::FlatGradient fg;
    ee_.backwardPartial(gs.flat, gs.ee, grad_pe, grad_ve, gs.v_D, &eg, &fg);
    Vec3 ga, gj;
    ee_.flatness().backward(gs.flat, fg, &ga, &gj);
    ga += eg.a_b;
    if (level >= 3) {
      // J_oe = ||f - ||f|| o||^2 with f = a + g e3 (per unit mass).
      const Vec3& o = scene_.grasp.o_des_W;
      const Vec3 f = gs.a_b + robot_.platform.gravity_m_s2 * e3();
      const Vec3 r = f - f.norm() * o;
      const double joe = settings_.grasp_orientation_weight * r.squaredNorm();
      terms_[static_cast<int>(Term::kGraspOrientation)] = joe;
      cost += joe;
      ga += 2.0 * settings_.grasp_orientation_weight * (r - gs.flat.z_B * o.dot(r));
    }
    Vec6 gp, gv, gacc, gjerk;
    gp << eg.p_b, eg.p_D;
    gv << eg.v_b, eg.v_D;
    gacc << ga, Vec3::Zero();
    gjerk << gj, Vec3::Zero();
    for (int k = 0; k < 6; ++k) {
      Vec6 row = traj::monomialDerivative(k, 0, t) * gp + traj::monomialDerivative(k, 1, t) * gv +
                 traj::monomialDerivative(k, 2, t) * gacc +
                 traj::monomialDerivative(k, 3, t) * gjerk;
      grad_c_.row(6 * piece + k) += row.transpose();
    }
    const Vec6 v = minco_.pieceDerivative(piece, t, 1), a = minco_.pieceDerivative(piece, t, 2);
    const Vec6 jj = minco_.pieceDerivative(piece, t, 3), sn = minco_.pieceDerivative(piece, t, 4);
    grad_T_[piece] += gp.dot(v) + gv.dot(a) + gacc.dot(jj) + gjerk.dot(sn);
  }

  if (grad != nullptr) {
    minco_.propagateGradient(grad_c_, grad_T_, &grad_q_, &grad_dur_);
    grad->resize(numVariables());
    grad->head(nw) = Eigen::Map<const VecX>(grad_q_.data(), nw);
    if (grad_z_direct.size() > 0) {
      grad->head(nw) += grad_z_direct.head(nw);
      grad_dur_ += grad_z_direct.tail(m);
    }
    for (int i = 0; i < m; ++i)
      (*grad)[nw + i] = grad_dur_[i] * duration_map_.derivative(x[nw + i]);
  }
  return cost;
}

}  // namespace talon::opt
