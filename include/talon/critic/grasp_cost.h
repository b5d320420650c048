/// @file
/// The frozen critic as the optimizer's grasping cost (`eq:eac_grasping_cost`):
/// \f[ J_{EAC}(z) = J_{generic}(z) + \lambda_{EAC} E_{EAC}(\Psi(c, z))
///     + \lambda_{support} \sum_k \max(0, |\hat\xi_k| - n_\sigma)^2, \f]
/// with \f$\hat\xi\f$ the features standardized by the critic's training statistics and the sum
/// over the features that depend on z (the condition block is fixed during a solve). The
/// gradient reaches z through the ensemble's input gradient and the feature map's
/// coefficient-level pullback, so the optimizer's one MINCO adjoint solve serves every term.
#pragma once

#include <memory>
#include <string>

#include "talon/core/enum_names.h"
#include "talon/critic/critic.h"
#include "talon/critic/features.h"
#include "talon/critic/settings.h"
#include "talon/opt/problem.h"

namespace talon::critic {

/// The grasping costs a plan can use (`--grasp-cost`, Python's grasp_cost=).
enum class GraspCostKind {
  kPvo,  ///< the prescribed position, velocity and orientation terms (`eq:pvo_grasping_cost`)
  kEac,  ///< the frozen critic (`eq:eac_grasping_cost`)
};

/// The learned grasping cost; install it with opt::ProblemModel::withGraspCost().
class EacGraspCost final : public opt::GraspCost {
 public:
  /// @p map must use the critic's feature settings; throws InputError when the critic's input
  /// size does not match the map's features.
  EacGraspCost(std::shared_ptr<const Critic> critic, const ScoreSettings& score,
               const CostSettings& cost, FeatureMap map);

  Value evaluate(const scene::Condition& condition, const traj::MincoS3& minco, const VecX& z,
                 const Gradient* gradient) const override;

  const Critic& critic() const { return *critic_; }
  const FeatureMap& featureMap() const { return map_; }
  const CostSettings& settings() const { return cost_; }

 private:
  std::shared_ptr<const Critic> critic_;
  ScoreSettings score_;
  CostSettings cost_;
  FeatureMap map_;
};

/// The learned grasping cost of a critic model and a critic settings file (its score and cost
/// sections) for plans of @p layout by @p robot in @p scene; throws InputError / ConfigError
/// naming the file.
std::shared_ptr<const EacGraspCost> loadEacGraspCost(const std::string& critic_path,
                                                     const std::string& settings_path,
                                                     const traj::ZLayout& layout,
                                                     const robot::RobotParams& robot,
                                                     const scene::Scene& scene);

}  // namespace talon::critic

template <>
struct talon::EnumNames<talon::critic::GraspCostKind> {
  static constexpr const char* names[] = {"pvo", "eac"};
};
