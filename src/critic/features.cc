#include "talon/critic/features.h"

#include <fmt/format.h>

#include <array>
#include <cmath>

#include "talon/core/error.h"

namespace talon::critic {

namespace {
constexpr std::array<const char*, FeatureLayout::kDescriptor> kDescriptorNames = {
    "p_b.x", "p_b.y", "p_b.z", "v_b.x", "v_b.y", "v_b.z", "a_b.x", "a_b.y",
    "a_b.z", "p_D.x", "p_D.y", "p_D.z", "v_D.x", "v_D.y", "v_D.z"};

// A feature time: the piece, the local time in it and d(local time)/d(duration k).
struct TimePoint {
  int piece = 0;
  double tau = 0.0;
  VecX dtau_dT;
};

// The time t_g + offset, clamped to [0, T]. Unclamped, tau = sum_{k<g} T_k + offset -
// sum_{k<i} T_k, so dtau/dT_k = [k < g] - [k < i]; a clamped time does not move with z.
TimePoint timePoint(const traj::MincoS3& minco, int grasp, double offset) {
  const VecX& d = minco.durations();
  const int m = minco.pieces();
  TimePoint p;
  p.dtau_dT = VecX::Zero(m);
  const double t = d.head(grasp).sum() + offset;
  if (offset == 0.0) {  // the grasp waypoint itself: the end of piece g - 1
    p.piece = grasp - 1;
    p.tau = d[grasp - 1];
    p.dtau_dT[grasp - 1] = 1.0;
    return p;
  }
  if (t <= 0.0) return p;  // piece 0 at its start
  if (t >= d.sum()) {
    p.piece = m - 1;
    p.tau = d[m - 1];
    p.dtau_dT[m - 1] = 1.0;  // the end point moves with the last duration
    return p;
  }
  p.piece = minco.locate(t, &p.tau);
  for (int k = 0; k < m; ++k)
    p.dtau_dT[k] = (k < grasp ? 1.0 : 0.0) - (k < p.piece ? 1.0 : 0.0);
  return p;
}

// Adds dL/d(derivative of order k at the point) = G[k] (k = 0..3, 6-vectors) to the coefficient
// gradient and the explicit duration gradient (through the point's time).
void addPointGradient(const traj::MincoS3& minco, const TimePoint& p, const std::array<Vec6, 4>& g,
                      MatX6* grad_c, VecX* grad_T) {
  double dl_dtau = 0.0;
  for (int order = 0; order < 4; ++order) {
    if (g[order].isZero(0.0)) continue;
    for (int n = order; n < traj::MincoS3::kCoeffs; ++n)
      grad_c->row(traj::MincoS3::kCoeffs * p.piece + n) +=
          traj::monomialDerivative(n, order, p.tau) * g[order].transpose();
    dl_dtau += g[order].dot(minco.pieceDerivative(p.piece, p.tau, order + 1));
  }
  *grad_T += dl_dtau * p.dtau_dT;
}

// The descriptor phi at a point (platform position relative to the local origin).
void descriptor(const traj::MincoS3& minco, const TimePoint& p, const Vec3& origin_W,
                Eigen::Ref<VecX> out) {
  const Vec6 x = minco.pieceDerivative(p.piece, p.tau, 0);
  const Vec6 v = minco.pieceDerivative(p.piece, p.tau, 1);
  const Vec6 a = minco.pieceDerivative(p.piece, p.tau, 2);
  out.segment<3>(0) = x.head<3>() - origin_W;
  out.segment<3>(3) = v.head<3>();
  out.segment<3>(6) = a.head<3>();
  out.segment<3>(9) = x.tail<3>();
  out.segment<3>(12) = v.tail<3>();
}
}  // namespace

const char* descriptorName(int k) {
  TALON_DEMAND(k >= 0 && k < FeatureLayout::kDescriptor, "descriptorName: index out of range");
  return kDescriptorNames[k];
}

std::string featureName(const FeatureLayout& layout, int k) {
  static const char* kCondition[] = {"c.start.x", "c.start.y", "c.start.z",
                                     "c.end.x",   "c.end.y",   "c.end.z"};
  static const char* kEta[] = {"eta.log_T", "eta.t_g_over_T", "eta.grasp_distance"};
  static const char* kPhi[] = {"pre", "g", "post"};
  if (k < 6) return kCondition[k];
  if (k < layout.z()) {
    const std::size_t e = static_cast<std::size_t>(k - 6);
    return e < layout.task_entries.size() ? "c." + layout.task_entries[e] : fmt::format("c.{}", k);
  }
  if (k < layout.eta()) return fmt::format("z.{}", k - layout.z());
  if (k < layout.phi(0)) return kEta[k - layout.eta()];
  const int block = (k - layout.phi(0)) / FeatureLayout::kDescriptor;
  return fmt::format("{}.{}", kPhi[block], descriptorName(k - layout.phi(block)));
}

FeatureMap::FeatureMap(const FeatureSettings& settings, const traj::ZLayout& layout,
                       const robot::RobotParams& robot, const scene::Scene& scene)
    : settings_(settings),
      layout_(layout),
      features_{layout.size(), scene.conditionSize(), scene::taskConditionNames(scene.task)},
      ee_(robot),
      grasp_point_W_(scene.keyPoint()) {}

VecX FeatureMap::compute(const scene::Condition& c, const VecX& z, traj::MincoS3* minco,
                         MatX* jacobian) const {
  if (z.size() != layout_.size())
    throw InputError(
        fmt::format("features: z has {} entries, the layout {}", z.size(), layout_.size()));
  VecX psi = ofBuilt(c, z, *minco);
  if (jacobian != nullptr) {
    const FeatureLayout& f = features_;
    jacobian->setZero(f.size(), z.size());
    jacobian->block(f.z(), 0, z.size(), z.size()).setIdentity();
    VecX unit = VecX::Zero(f.size());
    for (int row = f.eta(); row < f.size(); ++row) {
      unit.setZero();
      unit[row] = 1.0;
      jacobian->row(row) = pullback(z, minco, unit).transpose();
    }
  }
  return psi;
}

VecX FeatureMap::ofBuilt(const scene::Condition& c, const VecX& z,
                         const traj::MincoS3& built) const {
  TALON_DEMAND(z.size() == layout_.size() && built.pieces() == layout_.pieces(),
               "FeatureMap::ofBuilt: sizes do not match");
  const traj::MincoS3* minco = &built;
  const FeatureLayout& f = features_;
  const int grasp = layout_.graspWaypoint();
  VecX psi(f.size());
  // The condition as the trajectory's world endpoints carry it (local = world - grasp point).
  psi.head<3>() = (c.start_local_m + grasp_point_W_) - grasp_point_W_;
  psi.segment<3>(3) = (c.end_local_m + grasp_point_W_) - grasp_point_W_;
  TALON_DEMAND(c.task.size() == f.condition_size - 6,
               "FeatureMap::ofBuilt: the condition is not of the map's task");
  psi.segment(6, c.task.size()) = c.task;
  psi.segment(f.z(), z.size()) = z;
  const double total = minco->totalDuration();
  const double t_g = traj::graspTime(minco->durations(), grasp);
  psi[f.eta()] = std::log(total);
  psi[f.eta() + 1] = t_g / total;
  {
    const TimePoint p = timePoint(*minco, grasp, 0.0);
    const Vec6 x = minco->pieceDerivative(p.piece, p.tau, 0);
    const Vec6 v = minco->pieceDerivative(p.piece, p.tau, 1);
    const Vec6 a = minco->pieceDerivative(p.piece, p.tau, 2);
    const Vec6 j = minco->pieceDerivative(p.piece, p.tau, 3);
    const robot::EndEffectorState ee =
        ee_.evaluate(x.head<3>(), v.head<3>(), a.head<3>(), j.head<3>(), x.tail<3>(), v.tail<3>());
    psi[f.eta() + 2] = (ee.p_W - grasp_point_W_).norm();
  }
  const Vec3& origin = grasp_point_W_;
  const double offsets[3] = {-settings_.pre_offset_s, 0.0, settings_.post_offset_s};
  for (int k = 0; k < 3; ++k)
    descriptor(*minco, timePoint(*minco, grasp, offsets[k]), origin,
               psi.segment(f.phi(k), FeatureLayout::kDescriptor));
  return psi;
}

VecX FeatureMap::pullback(const VecX& z, traj::MincoS3* minco, const VecX& g) const {
  TALON_DEMAND(g.size() == features_.size() && minco->pieces() == layout_.pieces() &&
                   z.size() == layout_.size(),
               "FeatureMap::pullback: sizes do not match (call compute() first)");
  const int m = layout_.pieces();
  VecX grad_z = VecX::Zero(z.size());
  MatX6 grad_c = MatX6::Zero(traj::MincoS3::kCoeffs * m, traj::MincoS3::kDim);
  VecX grad_T = VecX::Zero(m);
  accumulate(*minco, g, &grad_c, &grad_T, &grad_z);
  Mat6X grad_q(traj::MincoS3::kDim, m - 1);
  VecX grad_d(m);
  minco->propagateGradient(grad_c, grad_T, &grad_q, &grad_d);
  grad_z.head(layout_.waypointEntries()) += Eigen::Map<const VecX>(grad_q.data(), grad_q.size());
  grad_z.tail(m) += grad_d;
  return grad_z;
}

void FeatureMap::accumulate(const traj::MincoS3& built, const VecX& g, MatX6* grad_c, VecX* grad_T,
                            VecX* grad_z) const {
  const FeatureLayout& f = features_;
  const int m = layout_.pieces();
  TALON_DEMAND(g.size() == f.size() && built.pieces() == m && grad_z->size() == layout_.size() &&
                   grad_c->rows() == traj::MincoS3::kCoeffs * m && grad_T->size() == m,
               "FeatureMap::accumulate: sizes do not match");
  const traj::MincoS3* minco = &built;
  const int grasp = layout_.graspWaypoint();
  *grad_z += g.segment(f.z(), layout_.size());
  // eta: log T and t_g / T depend on the durations directly.
  const VecX& d = minco->durations();
  const double total = d.sum();
  const double t_g = traj::graspTime(d, grasp);
  for (int k = 0; k < m; ++k)
    (*grad_T)[k] +=
        g[f.eta()] / total + g[f.eta() + 1] * ((k < grasp ? total : 0.0) - t_g) / (total * total);
  // eta: b_g through the world end-effector position at t_g.
  if (g[f.eta() + 2] != 0.0) {
    const TimePoint p = timePoint(*minco, grasp, 0.0);
    const Vec6 x = minco->pieceDerivative(p.piece, p.tau, 0);
    const Vec6 v = minco->pieceDerivative(p.piece, p.tau, 1);
    const Vec6 a = minco->pieceDerivative(p.piece, p.tau, 2);
    const Vec6 j = minco->pieceDerivative(p.piece, p.tau, 3);
    const robot::EndEffectorKinematics& ee = ee_;
    const robot::EndEffectorState s =
        ee.evaluate(x.head<3>(), v.head<3>(), a.head<3>(), j.head<3>(), x.tail<3>(), v.tail<3>());
    const Vec3 dp = s.p_W - grasp_point_W_;
    const double b = dp.norm();
    if (b > 1e-12) {
      const robot::EndEffectorGradient eg =
          ee.gradient(x.head<3>(), v.head<3>(), a.head<3>(), j.head<3>(), x.tail<3>(), v.tail<3>(),
                      g[f.eta() + 2] * dp / b, Vec3::Zero());
      std::array<Vec6, 4> gk;
      gk[0] << eg.p_b, eg.p_D;
      gk[1] << eg.v_b, eg.v_D;
      gk[2] << eg.a_b, Vec3::Zero();
      gk[3] << eg.j_b, Vec3::Zero();
      addPointGradient(*minco, p, gk, grad_c, grad_T);
    }
  }
  // phi at the three times.
  const double offsets[3] = {-settings_.pre_offset_s, 0.0, settings_.post_offset_s};
  for (int k = 0; k < 3; ++k) {
    const auto gp = g.segment(f.phi(k), FeatureLayout::kDescriptor);
    if (gp.isZero(0.0)) continue;
    std::array<Vec6, 4> gk;
    gk[0] << gp.segment<3>(0), gp.segment<3>(9);
    gk[1] << gp.segment<3>(3), gp.segment<3>(12);
    gk[2] << gp.segment<3>(6), Vec3::Zero();
    gk[3].setZero();
    addPointGradient(*minco, timePoint(*minco, grasp, offsets[k]), gk, grad_c, grad_T);
  }
}

CriticEvaluation judgeTrajectory(const Critic& critic, const ScoreSettings& score,
                                 const FeatureMap& map, const scene::Condition& c, const VecX& z,
                                 traj::MincoS3* minco, bool gradient, VecX* features,
                                 MatX* jacobian) {
  if (critic.inputSize() != map.size())
    throw InputError(fmt::format("the critic takes {} features, the planner gives {}",
                                 critic.inputSize(), map.size()));
  const VecX psi = map.compute(c, z, minco, jacobian);
  if (features != nullptr) *features = psi;
  return critic.evaluate(psi, score, gradient);
}

}  // namespace talon::critic
