/// @file
/// Settings of the deployed planner (`subsec:deployment_generation`), loaded from
/// config/deploy.yaml: how many optimizer calls a plan may use and the fixed perturbations of
/// the prior's prediction that the retries start from; the moving task's receding horizon.
#pragma once

#include <cstdint>
#include <string>

#include "talon/core/schema.h"

namespace talon::deploy {

// Field list: X(type, name, default, unit, range, doc); see talon/core/schema.h.
#define TALON_DEPLOY_FIELDS(X)                                                              \
  X(int, max_calls, 4, "", Range::closed(1, 64),                                            \
    "optimizer calls, the nominal prediction included")                                     \
  X(double, perturbation_sigma, 0.8, "", Range::closed(0.0, 5.0),                           \
    "std of the fixed perturbations (normalized prior units) added to the prediction")      \
  X(std::uint64_t, perturbation_seed, 11, "", Range::nonNegative(),                         \
    "the fixed perturbations delta_k ~ N(0, sigma^2 I) are drawn once from this seed, the " \
    "same for every condition")                                                             \
  X(double, replan_rate_hz, 50.0, "Hz", Range::closed(1.0, 500.0),                          \
    "the moving task's receding horizon: replans per second")                               \
  X(double, replan_deadline_s, 0.02, "s", Range::closed(1e-6, 1.0),                         \
    "a replan switches in this long after its observation; one whose solve takes longer "   \
    "is late and dropped (the previous reference flies on)")                                \
  X(double, replan_stop_before_s, 0.3, "s", Range::nonNegative(),                           \
    "no replan switches in later than this before the grasp time")                          \
  X(int, replan_max_iterations, 30, "", Range::closed(1, 10000),                            \
    "L-BFGS iteration limit of a replan (warm-started from the previous solution)")
struct DeploySettings {
  TALON_DECLARE_FIELDS(TALON_DEPLOY_FIELDS)
  static const Schema<DeploySettings>& schema();
  /// Throws ConfigError naming @p source and the field.
  void validate(const std::string& source = "<defaults>") const;
};

/// Loads and validates a deploy file (absent fields keep their defaults).
DeploySettings loadDeploySettings(const std::string& path);
/// Path of config/deploy.yaml.
std::string defaultDeployPath();

/// Every field of the settings file @p file (empty: the shipped one) of kind @p which -- robot,
/// optimizer, heuristic, sim, evolution, critic or deploy -- with its value, unit, range and
/// meaning (`talon config show`). InputError for an unknown kind.
std::string settingsTable(const std::string& which, const std::string& file = "");

}  // namespace talon::deploy
