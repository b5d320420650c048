#include "talon/opt/problem.h"

#include <cmath>
#include <limits>

#include "talon/core/error.h"

namespace talon::opt {

Workspace::Workspace(const ProblemModel& model) {
  const int m = model.settings().pieces;
  waypoints_.resize(6, m - 1);
  durations_.resize(m);
  grad_c_.resize(traj::MincoS3::kCoeffs * m, 6);
  grad_T_.resize(m);
}

ProblemModel::ProblemModel(const robot::RobotParams& robot, const scene::Scene& scene,
                           const OptimizerSettings& settings)
    : robot_(robot),
      scene_(scene),
      settings_(settings),
      delta_(robot.delta),
      ee_(robot),
      duration_map_(settings.duration_scale_s),
      grasp_point_W_(scene.keyPoint()) {
  robot_.validate();
  settings_.validate();
  const TermContext context{robot_, scene_, settings_};
  sampled_ = defaultSampledTerms(context);
  grasp_ = defaultGraspTerms(context);
}

ProblemModel ProblemModel::withGraspCost(std::shared_ptr<const GraspCost> cost) const {
  ProblemModel m = *this;
  m.grasp_cost_ = std::move(cost);
  return m;
}

ProblemModel ProblemModel::withIterationLimit(int max_iterations) const {
  TALON_DEMAND(max_iterations >= 1, "ProblemModel::withIterationLimit: limit below 1");
  ProblemModel m = *this;
  m.settings_.lbfgs.max_iterations = max_iterations;
  return m;
}

ProblemModel ProblemModel::withTerm(std::shared_ptr<const SampledTerm> term) const {
  TALON_DEMAND(term != nullptr, "ProblemModel::withTerm: no term");
  ProblemModel m = *this;
  m.sampled_.push_back(std::move(term));
  return m;
}

Endpoints ProblemModel::endpoints(const scene::Condition& condition) const {
  return {scene_.localToWorld(condition.start_local_m), scene_.localToWorld(condition.end_local_m)};
}

void ProblemModel::boundary(const scene::Condition& condition, Mat63* head, Mat63* tail) const {
  const Endpoints e = endpoints(condition);
  head->setZero();
  tail->setZero();
  if (condition.start_motion) {
    const scene::Condition::Motion& m = *condition.start_motion;
    head->col(0) << e.start_W, m.p_D;
    head->col(1) = m.v;
    head->col(2) = m.a;
  } else {
    head->col(0) << e.start_W, robot_.delta.home_D_m;
  }
  tail->col(0) << e.end_W, robot_.delta.home_D_m;
}

void ProblemModel::prepare(const scene::Condition& condition, Workspace& ws) const {
  Mat63 head, tail;
  boundary(condition, &head, &tail);
  if (ws.ready_ && head == ws.minco_.head() && tail == ws.minco_.tail()) return;
  ws.minco_.reset(head, tail, settings_.pieces);
  ws.ready_ = true;
}

VecX ProblemModel::variablesFromZ(const VecX& z) const {
  const traj::ZLayout layout = settings_.layout();
  TALON_DEMAND(z.size() == layout.size(), "z has the wrong size");
  VecX x = z;
  for (int i = 0; i < layout.pieces(); ++i)
    x[layout.durationOffset() + i] = duration_map_.toTau(layout.duration(z, i));
  return x;
}

VecX ProblemModel::zFromVariables(const VecX& x) const {
  const traj::ZLayout layout = settings_.layout();
  TALON_DEMAND(x.size() == layout.size(), "x has the wrong size");
  VecX z = x;
  for (int i = 0; i < layout.pieces(); ++i)
    layout.duration(z, i) = duration_map_.toDuration(x[layout.durationOffset() + i]);
  return z;
}

void ProblemModel::buildTrajectory(const scene::Condition& condition, const VecX& z,
                                   traj::MincoS3* minco) const {
  const int m = settings_.pieces;
  Mat63 head, tail;
  boundary(condition, &head, &tail);
  minco->reset(head, tail, m);
  minco->generate(Eigen::Map<const Mat6X>(z.data(), 6, m - 1), z.tail(m));
}

traj::SampledTrajectory ProblemModel::sampleTrajectory(const scene::Condition& condition,
                                                       const VecX& z, double rate_hz) const {
  traj::MincoS3 minco;
  buildTrajectory(condition, z, &minco);
  return traj::SampledTrajectory::fromMinco(minco, graspTime(z), rate_hz);
}

std::vector<Vec3> ProblemModel::endEffectorPositions(const traj::SampledTrajectory& s) const {
  std::vector<Vec3> out(s.size());
  for (int k = 0; k < s.size(); ++k)
    out[k] = ee_.evaluate(s.p_b[k], s.v_b[k], s.a_b[k], s.j_b[k], s.p_D[k], s.v_D[k]).p_W;
  return out;
}

GraspState ProblemModel::graspState(const traj::MincoS3& minco,
                                    const scene::Condition& condition) const {
  GraspState g;
  g.condition = &condition;
  const int piece = settings_.grasp_waypoint - 1;
  const double t = minco.durations()[piece];
  g.grasp_time_s = traj::graspTime(minco.durations(), settings_.grasp_waypoint);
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

SampleState ProblemModel::sampleState(const Vec6& p, const Vec6& v, const Vec6& a, const Vec6& j,
                                      double t_s, bool after_key_time,
                                      const scene::Condition& condition) const {
  SampleState s;
  s.condition = &condition;
  s.t_s = t_s;
  // The grasp carries the object after t_g, the place until t_g.
  s.carrying = scene_.carriedBeforeKeyTime() ? !after_key_time : after_key_time;
  s.p_b = p.head<3>();
  s.v_b = v.head<3>();
  s.a_b = a.head<3>();
  s.j_b = j.head<3>();
  s.p_D = p.tail<3>();
  s.v_D = v.tail<3>();
  s.flat = ee_.flatness().forward(s.a_b, s.j_b);
  delta_.analyze(s.p_D, s.v_D, &s.arm);
  s.r_mid_B = robot_.platform.p_B_D_m + 0.5 * s.p_D;
  s.r_ee_B = robot_.platform.p_B_D_m + s.p_D;
  s.p_mid_W = s.flat.R_WB * s.r_mid_B + s.p_b;
  s.p_ee_W = s.flat.R_WB * s.r_ee_B + s.p_b;
  return s;
}

double ProblemModel::evaluate(const scene::Condition& condition, const VecX& x, VecX* grad,
                              Workspace& ws) const {
  const int m = settings_.pieces;
  const int nw = 6 * (m - 1);
  ws.terms_.fill(0.0);
  if (!x.allFinite()) {
    if (grad != nullptr) grad->setZero(x.size());
    return std::numeric_limits<double>::infinity();
  }
  prepare(condition, ws);
  traj::MincoS3& minco = ws.minco_;
  MatX6& grad_c = ws.grad_c_;
  VecX& grad_T = ws.grad_T_;
  TermValues& terms = ws.terms_;
  ws.waypoints_ = Eigen::Map<const Mat6X>(x.data(), 6, m - 1);
  for (int i = 0; i < m; ++i)
    ws.durations_[i] = duration_map_.toDuration(x[nw + i]);
  minco.generate(ws.waypoints_, ws.durations_);
  const MatX6& c = minco.coefficients();
  const VecX& durations = ws.durations_;

  grad_c.setZero();
  grad_T.setZero();
  double cost = 0.0;

  // Flight effort: jerk energy and time.
  if (settings_.energy_weight > 0.0) {
    const double e = settings_.energy_weight * minco.energy();
    terms[static_cast<int>(Term::kEnergy)] = e;
    cost += e;
    minco.addEnergyGradient(&grad_c, &grad_T);  // into the zeroed buffers
    grad_c *= settings_.energy_weight;
    grad_T *= settings_.energy_weight;
  }
  const double time_cost = settings_.time_weight * durations.sum();
  terms[static_cast<int>(Term::kTime)] = time_cost;
  cost += time_cost;
  grad_T.array() += settings_.time_weight;

  // Sampled terms.
  const int n_samples = settings_.samples_per_piece;
  double piece_start_s = 0.0;  // trajectory time at the start of piece i
  for (int i = 0; i < m; ++i) {
    const double T = durations[i];
    const double dt = T / n_samples;
    // Pieces g+1 .. M are after t_g (the grasp carries the object there: its bottom must clear
    // the tables; the grasp instant itself, s == 0 of piece g+1, is where it leaves them).
    const bool after_key_time = i >= settings_.grasp_waypoint;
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
      const SampleState state =
          sampleState(pos, vel, acc, jer, piece_start_s + t, after_key_time, condition);
      Penalty penalty(w, settings_.hinge_smoothing, &terms);
      SampleGradient g;
      for (const auto& term : sampled_)
        term->penalize(state, penalty, &g);
      // The world points' gradients through the attitude and the arm.
      if (!g.mid_W.isZero(0.0) || !g.ee_W.isZero(0.0)) {
        g.p_b += g.mid_W + g.ee_W;
        g.p_D += state.flat.R_WB.transpose() * (0.5 * g.mid_W + g.ee_W);
        g.flat.R_WB += g.mid_W * state.r_mid_B.transpose() + g.ee_W * state.r_ee_B.transpose();
        g.flat_active = true;
      }
      if (g.flat_active) {
        Vec3 ga, gj;
        ee_.flatness().backward(state.flat, g.flat, &ga, &gj);
        g.a_b += ga;
        g.j_b += gj;
        g.active = true;
      }
      const double sample_cost = penalty.cost();
      if (!g.active && sample_cost == 0.0) continue;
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
        grad_c.row(6 * i + k) += row.transpose();
      }
      const Vec6 snap = (24 * c4 + 120 * c5 * tp[1]).transpose();
      // d/dT_i: the weight scales with T_i, the sample time is (s / N) T_i.
      grad_T[i] += sample_cost / T + (static_cast<double>(s) / n_samples) *
                                         (gp.dot(vel) + gv.dot(acc) + ga.dot(jer) + gj.dot(snap));
      // A term that depends on the sample's time (a moving object): t = T_1 + .. + T_{i-1} +
      // (s / N) T_i.
      if (g.t != 0.0) {
        for (int j = 0; j < i; ++j)
          grad_T[j] += g.t;
        grad_T[i] += (static_cast<double>(s) / n_samples) * g.t;
      }
    }
    piece_start_s += T;
  }

  // Grasp: a learned grasp cost, or the grasp terms of the objective level at t_g (the end of
  // the grasp waypoint's piece).
  const int level = static_cast<int>(settings_.objective_level);
  VecX grad_z_direct;
  if (grasp_cost_ != nullptr) {
    const VecX z = zFromVariables(x);
    GraspCost::Value value;
    if (grad != nullptr) {
      grad_z_direct = VecX::Zero(z.size());
      const GraspCost::Gradient g{&grad_c, &grad_T, &grad_z_direct};
      value = grasp_cost_->evaluate(condition, minco, z, &g);
    } else {
      value = grasp_cost_->evaluate(condition, minco, z, nullptr);
    }
    terms[static_cast<int>(Term::kGraspLearned)] = value.grasp;
    terms[static_cast<int>(Term::kSupport)] = value.support;
    cost += value.grasp + value.support;
  } else if (level >= 1) {
    const int piece = settings_.grasp_waypoint - 1;
    const double t = durations[piece];
    const GraspState gs = graspState(minco, condition);
    GraspGradient gg;
    for (const auto& term : grasp_) {
      if (term->level() > level) continue;
      const double value = term->penalize(gs, &gg);
      terms[static_cast<int>(term->category())] += value;
      cost += value;
    }
    robot::EndEffectorGradient eg;
    robot::FlatGradient fg;
    ee_.backwardPartial(gs.flat, gs.ee, gg.p_e_W, gg.v_e_W, gs.v_D, &eg, &fg);
    Vec3 ga, gj;
    ee_.flatness().backward(gs.flat, fg, &ga, &gj);
    ga += eg.a_b;
    ga += gg.a_b;
    eg.p_b += gg.p_b;
    Vec6 gp, gv, gacc, gjerk;
    gp << eg.p_b, eg.p_D;
    gv << eg.v_b, eg.v_D;
    gacc << ga, Vec3::Zero();
    gjerk << gj, Vec3::Zero();
    for (int k = 0; k < 6; ++k) {
      Vec6 row = traj::monomialDerivative(k, 0, t) * gp + traj::monomialDerivative(k, 1, t) * gv +
                 traj::monomialDerivative(k, 2, t) * gacc +
                 traj::monomialDerivative(k, 3, t) * gjerk;
      grad_c.row(6 * piece + k) += row.transpose();
    }
    const Vec6 v = minco.pieceDerivative(piece, t, 1), a = minco.pieceDerivative(piece, t, 2);
    const Vec6 jj = minco.pieceDerivative(piece, t, 3), sn = minco.pieceDerivative(piece, t, 4);
    grad_T[piece] += gp.dot(v) + gv.dot(a) + gacc.dot(jj) + gjerk.dot(sn);
    // A moving target: t_g = T_1 + .. + T_g.
    for (int j = 0; j <= piece; ++j)
      grad_T[j] += gg.t_g;
  }

  if (grad != nullptr) {
    minco.propagateGradient(grad_c, grad_T, &ws.grad_q_, &ws.grad_dur_);
    grad->resize(numVariables());
    grad->head(nw) = Eigen::Map<const VecX>(ws.grad_q_.data(), nw);
    if (grad_z_direct.size() > 0) {
      grad->head(nw) += grad_z_direct.head(nw);
      ws.grad_dur_ += grad_z_direct.tail(m);
    }
    for (int i = 0; i < m; ++i)
      (*grad)[nw + i] = ws.grad_dur_[i] * duration_map_.derivative(x[nw + i]);
  }
  return cost;
}

}  // namespace talon::opt
