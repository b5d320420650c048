/// @file
/// The settings of Online Evolution (`subsec:online_evolution`, config/evolution.yaml): the
/// CEM schedule, the elite refinement and the replay updates (train/evolution.h runs it).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "talon/core/schema.h"

namespace talon::learn {

/// Settings of Online Evolution (config/evolution.yaml).
#define TALON_EVOLUTION_FIELDS(X)                                                               \
  X(int, conditions_per_round, 100, "", Range::atLeast(1),                                      \
    "new conditions per round (the prior is fixed within a round)")                             \
  X(int, selected_target, 12000, "", Range::atLeast(1),                                         \
    "stop when the replay buffer has received this many targets")                               \
  X(std::vector<int>, candidates, (std::vector<int>{8, 6, 4}), "", Range::atLeast(1),           \
    "K_t schedule, start -> end: nominal + K_t - 1 Gaussian samples")                           \
  X(std::vector<double>, sigma, (std::vector<double>{0.6, 0.4, 0.2}), "", Range::nonNegative(), \
    "sampling std in normalized units (Sigma_t = sigma_t^2 I), start -> end")                   \
  X(int, schedule_rounds, 20, "", Range::atLeast(1),                                            \
    "rounds over which the schedules go from start to end")                                     \
  X(int, max_calls, 4, "", Range::atLeast(1),                                                   \
    "optimizer calls per elite: 1 + re-optimizations while iterations > tau_iter")              \
  X(int, tau_iter, 10, "", Range::atLeast(1), "tau_iter^target of the selected inputs")         \
  X(int, update_steps, 200, "", Range::atLeast(0),                                              \
    "regression steps on the replay buffer per round")                                          \
  X(int, batch_size, 512, "", Range::atLeast(1), "replay batch")                                \
  X(double, learning_rate, 3e-5, "", Range::positive(), "Adam")                                 \
  X(double, weight_decay, 1e-6, "", Range::nonNegative(), "Adam (L2)")                          \
  X(double, dropout, 0.05, "", Range::closed(0.0, 0.9), "during the updates")                   \
  X(int, buffer_capacity, 12000, "", Range::atLeast(1), "replay buffer size (oldest dropped)")  \
  X(std::uint64_t, seed, 1, "", Range::nonNegative(), "conditions, samples, updates")
struct EvolutionSettings {
  TALON_DECLARE_FIELDS(TALON_EVOLUTION_FIELDS)
  static const Schema<EvolutionSettings>& schema();

  /// K_t of round @p t (0-based), linear through the schedule, rounded.
  int candidatesAt(int t) const;
  /// sigma_t of round @p t.
  double sigmaAt(int t) const;
  /// Throws ConfigError naming @p source and the field.
  void validate(const std::string& source = "<defaults>") const;
};
/// Loads config/evolution.yaml-style files.
EvolutionSettings loadEvolutionSettings(const std::string& path);
/// Path of config/evolution.yaml.
std::string defaultEvolutionPath();

}  // namespace talon::learn
