/// @file
/// The critic's fixed feature map (`eq:eac_feature`):
/// \f[ \xi = \Psi(c, u^\star) = [c;\; u^\star;\; \eta;\; \varphi(t_{pre});\; \varphi(t_g);\;
///     \varphi(t_{post})] \in R^{90}, \f]
/// with c the condition (6, local frame, then the task's own entries: none for the grasp), u* = z*
/// (36: waypoints and durations), eta = [log T, t_g / T, b_g] (`eq:eac_temporal_features`; b_g =
/// distance of the planned world end-effector position at t_g to the task's key point, the
/// desired grasp point for the grasp) and the 15-dimensional descriptor phi(t) = [p_b (local
/// frame), v_b, a_b, ^D p_e, ^D v_e] (DESIGN.md section 8) at t_pre = t_g - pre_offset_s, t_g and
/// t_post = t_g + post_offset_s (clamped to [0, T]).
///
/// Derivatives: every entry but c is a smooth function of z (except where t_pre or t_post is
/// clamped); the vector-Jacobian product (dL/dPsi)^T dPsi/dz costs one MINCO adjoint solve, the
/// full Jacobian one solve per row of eta and phi.
#pragma once

#include <string>
#include <vector>

#include "talon/core/types.h"
#include "talon/critic/critic.h"
#include "talon/critic/settings.h"
#include "talon/robot/end_effector.h"
#include "talon/robot/robot_params.h"
#include "talon/scene/scene.h"
#include "talon/traj/minco.h"
#include "talon/traj/z_layout.h"

namespace talon::critic {

/// Offsets of the blocks of Psi for a decision vector of @p z_size entries.
struct FeatureLayout {
  static constexpr int kEta = 3;          ///< log T, t_g / T, b_g
  static constexpr int kDescriptor = 15;  ///< phi(t)
  int z_size = 36;                        ///< |z|
  /// |c|: the start and end (6) and the task's entries (scene::Scene::conditionSize).
  int condition_size = 6;
  /// Names of the task's condition entries (scene::taskConditionNames; none for the grasp).
  std::vector<std::string> task_entries = {};
  int z() const { return condition_size; }                         ///< first entry of u*
  int eta() const { return condition_size + z_size; }              ///< first entry of eta
  int phi(int k) const { return eta() + kEta + kDescriptor * k; }  ///< phi_pre, phi_g, phi_post
  int size() const { return phi(3); }                              ///< 6 + |z| + 48 (90 for |z| 36)
};

/// Names of the 15 descriptor entries ("p_b.x", ..., "v_D.z").
const char* descriptorName(int k);
/// Name of feature @p k of @p layout ("c.start.x", "z.12", "eta.log_T", "pre.v_b.z", ...).
std::string featureName(const FeatureLayout& layout, int k);

/// The feature map. Immutable apart from nothing: it holds the end-effector kinematics of the
/// robot and the scene's grasp point; the caller builds the trajectory (opt::ProblemModel::
/// buildTrajectory) and owns the MINCO workspace.
class FeatureMap {
 public:
  FeatureMap(const FeatureSettings& settings, const traj::ZLayout& layout,
             const robot::RobotParams& robot, const scene::Scene& scene);

  /// Psi(c, z) of the trajectory of (@p c, @p z) built into @p minco. @p jacobian (may be null)
  /// receives dPsi/dz (size() x |z|; one adjoint solve per row of eta and phi, in @p minco).
  /// Throws InputError for a z of the wrong size.
  VecX compute(const scene::Condition& c, const VecX& z, traj::MincoS3* minco,
               MatX* jacobian = nullptr) const;
  /// Psi(c, z) of the trajectory of z already built into @p minco (the optimizer's own).
  VecX ofBuilt(const scene::Condition& c, const VecX& z, const traj::MincoS3& minco) const;
  /// (dL/dPsi)^T dPsi/dz for the trajectory of z built into @p minco (one adjoint solve;
  /// @p minco keeps the trajectory).
  VecX pullback(const VecX& z, traj::MincoS3* minco, const VecX& grad_features) const;
  /// The same before the adjoint solve: adds (dL/dPsi)^T dPsi/d(coefficients) into @p grad_c,
  /// the explicit d/d(durations) into @p grad_T and the direct d/dz (the u* block) into
  /// @p grad_z, for the trajectory built into @p minco. A caller with gradients of its own on
  /// the same trajectory (the optimizer) propagates them all in one solve.
  void accumulate(const traj::MincoS3& minco, const VecX& grad_features, MatX6* grad_c,
                  VecX* grad_T, VecX* grad_z) const;

  /// Number of features.
  int size() const { return features_.size(); }
  const FeatureLayout& layout() const { return features_; }
  const FeatureSettings& settings() const { return settings_; }

 private:
  FeatureSettings settings_;
  traj::ZLayout layout_;
  FeatureLayout features_;
  robot::EndEffectorKinematics ee_;
  Vec3 grasp_point_W_;
};

/// The critic's verdict on the trajectory of (@p c, @p z) built into @p minco: Psi through
/// @p map, the ensemble's evaluation under @p score (with dE/dPsi when @p gradient); @p features
/// and @p jacobian (may be null) receive Psi and dPsi/dz.
CriticEvaluation judgeTrajectory(const Critic& critic, const ScoreSettings& score,
                                 const FeatureMap& map, const scene::Condition& c, const VecX& z,
                                 traj::MincoS3* minco, bool gradient, VecX* features = nullptr,
                                 MatX* jacobian = nullptr);

}  // namespace talon::critic
