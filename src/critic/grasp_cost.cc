#include "talon/critic/grasp_cost.h"

#include <fmt/format.h>

#include <cmath>

#include "talon/core/error.h"

namespace talon::critic {

EacGraspCost::EacGraspCost(std::shared_ptr<const Critic> critic, const ScoreSettings& score,
                           const CostSettings& cost, FeatureMap map)
    : critic_(std::move(critic)), score_(score), cost_(cost), map_(std::move(map)) {
  if (critic_ == nullptr) throw InputError("EAC grasp cost: no critic");
  if (critic_->inputSize() != map_.size())
    throw InputError(
        fmt::format("EAC grasp cost: the critic takes {} features, the layout gives {}",
                    critic_->inputSize(), map_.size()));
}

opt::GraspCost::Value EacGraspCost::evaluate(const scene::Condition& condition,
                                             const traj::MincoS3& minco, const VecX& z,
                                             const Gradient* gradient) const {
  const VecX psi = map_.ofBuilt(condition, z, minco);
  const CriticEvaluation e = critic_->evaluate(psi, score_, gradient != nullptr);
  Value v;
  v.grasp = cost_.lambda_eac * e.energy;
  // The support penalty on the standardized features that move with z.
  const VecX& mean = critic_->featureMean();
  const VecX& sd = critic_->featureStd();
  const int first = map_.layout().z();  // the features after the condition
  VecX g;
  if (gradient != nullptr) g = cost_.lambda_eac * e.energy_gradient;
  for (int k = first; k < psi.size(); ++k) {
    const double s = (psi[k] - mean[k]) / sd[k];
    const double excess = std::abs(s) - cost_.support_sigmas;
    if (excess <= 0.0) continue;
    v.support += cost_.lambda_support * excess * excess;
    if (gradient != nullptr)
      g[k] += cost_.lambda_support * 2.0 * excess * (s > 0.0 ? 1.0 : -1.0) / sd[k];
  }
  if (gradient != nullptr)
    map_.accumulate(minco, g, gradient->coefficients, gradient->durations, gradient->z);
  return v;
}

std::shared_ptr<const EacGraspCost> loadEacGraspCost(const std::string& critic_path,
                                                     const std::string& settings_path,
                                                     const traj::ZLayout& layout,
                                                     const robot::RobotParams& robot,
                                                     const scene::Scene& scene) {
  const CriticSettings settings = loadCriticSettings(settings_path);
  auto critic = std::make_shared<const Critic>(Critic::load(critic_path));
  FeatureMap map(critic->features(), layout, robot, scene);
  return std::make_shared<const EacGraspCost>(std::move(critic), settings.score, settings.cost,
                                              std::move(map));
}

}  // namespace talon::critic
