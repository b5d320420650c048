/// @file
/// Settings of the Execution-Aware Critic (`subsec:execution_aware_critic`), loaded from
/// config/critic.yaml: the feature times, the conservative score, EAC as a grasping cost, the
/// label collection's candidate pool and the training of the ensemble (the deployment rule is
/// deploy/settings.h).
#pragma once

#include <string>
#include <vector>

#include "talon/core/schema.h"
#include "talon/core/types.h"

namespace talon::critic {

// Field lists: X(type, name, default, unit, range, doc); see talon/core/schema.h.

/// The times of the local descriptors phi (`eq:eac_local_features`).
#define TALON_CRITIC_FEATURE_FIELDS(X)                                                           \
  X(double, pre_offset_s, 0.15, "s", Range::closed(0.0, 5.0),                                    \
    "t_pre = t_g - this (clamped to 0): the approach as the contact window opens (0.15 s "       \
    "before t_g in sim.yaml) while the gripper closes (SimSettings::gripperLeadS, ~0.15 s)")     \
  X(double, post_offset_s, 0.3, "s", Range::closed(0.0, 5.0),                                    \
    "t_post = t_g + this (clamped to T): the departure while the fingers hold and lift, inside " \
    "the 0.4 s contact window after t_g")
struct FeatureSettings {
  TALON_DECLARE_FIELDS(TALON_CRITIC_FEATURE_FIELDS)
  static const Schema<FeatureSettings>& schema();
};

/// The conservative energy and score (`eq:eac_conservative_logit`, `eq:eac_energy`).
#define TALON_CRITIC_SCORE_FIELDS(X)                                                           \
  X(double, beta, 1.0, "", Range::closed(0.0, 10.0),                                           \
    "conservative logit mu - beta sigma over the ensemble")                                    \
  X(Vec3, margins, (Vec3(0.0, 0.0, 0.0)), "", Range::closed(-20.0, 20.0),                      \
    "target logit m_h of contact, lift, complete (0 = probability 0.5)")                       \
  X(Vec3, weights, (Vec3(0.25, 0.25, 1.0)), "", Range::closed(0.0, 100.0),                     \
    "w_h of contact, lift, complete (complete is the task; the others shape the energy)")      \
  X(double, temperature, 1.0, "", Range::leftOpen(0.0, 100.0), "T, smoothness of the penalty") \
  X(bool, calibrated_tau, true, "", Range::unchecked(),                                        \
    "accept with the model's tau_EAC (calibrated by talon train critic); false: use `tau`")    \
  X(double, tau, -1.0, "", Range::closed(-1e3, 0.0),                                           \
    "tau_EAC when calibrated_tau is false: accept when s >= tau")
struct ScoreSettings {
  TALON_DECLARE_FIELDS(TALON_CRITIC_SCORE_FIELDS)
  static const Schema<ScoreSettings>& schema();
};

/// EAC as the optimizer's grasping cost (`eq:eac_grasping_cost`): lambda_EAC E_EAC(Psi) +
/// lambda_support J_support in place of the prescribed position, velocity and orientation terms.
#define TALON_CRITIC_COST_FIELDS(X)                                                           \
  X(double, lambda_eac, 1e4, "", Range::closed(0.0, 1e8), "lambda_EAC, weight of the energy") \
  X(double, lambda_support, 100.0, "", Range::closed(0.0, 1e8),                               \
    "lambda_support, weight of the support penalty")                                          \
  X(double, support_sigmas, 6.0, "", Range::leftOpen(0.0, 100.0),                             \
    "J_support = sum_k max(0, |standardized Psi_k| - support_sigmas)^2 over the features "    \
    "that depend on z")
struct CostSettings {
  TALON_DECLARE_FIELDS(TALON_CRITIC_COST_FIELDS)
  static const Schema<CostSettings>& schema();
};

/// The label collection's candidate pool per scene.
#define TALON_CRITIC_LABEL_FIELDS(X)                                                          \
  X(std::vector<double>, gaussian_scales, (std::vector<double>{0.2, 0.5}), "",                \
    Range::closed(0.0, 5.0),                                                                  \
    "std (normalized units) of the random perturbations of the Online prediction, one scale " \
    "per entry")                                                                              \
  X(int, per_scale, 1, "", Range::closed(0, 64), "random candidates per scale")               \
  X(int, scenes_per_chunk, 25, "", Range::closed(1, 100000),                                  \
    "scenes per checkpointed chunk (a kill loses at most one chunk's work)")
struct LabelSettings {
  TALON_DECLARE_FIELDS(TALON_CRITIC_LABEL_FIELDS)
  static const Schema<LabelSettings>& schema();
};

/// Training of the ensemble (`eq:eac_training_loss`, section "Training").
#define TALON_CRITIC_TRAIN_FIELDS(X)                                                           \
  X(int, models, 3, "", Range::closed(1, 16), "ensemble members")                              \
  X(std::vector<int>, hidden, (std::vector<int>{64, 32}), "", Range::closed(1, 4096),          \
    "hidden layer sizes (90-64-32-3)")                                                         \
  X(double, dropout, 0.1, "", Range::closed(0.0, 0.9), "after each hidden layer")              \
  X(double, learning_rate, 3e-4, "", Range::leftOpen(0.0, 1.0), "AdamW")                       \
  X(double, weight_decay, 1e-5, "", Range::closed(0.0, 1.0), "AdamW")                          \
  X(int, batch_size, 2048, "", Range::closed(1, 1000000), "mini-batch")                        \
  X(int, max_epochs, 50, "", Range::closed(1, 100000), "epoch limit")                          \
  X(int, patience, 8, "", Range::closed(1, 100000), "early stopping on the validation loss")   \
  X(double, clip_norm, 5.0, "", Range::leftOpen(0.0, 1e6), "gradient norm clip")               \
  X(double, pair_weight, 1.0, "", Range::closed(0.0, 100.0), "Bradley-Terry term")             \
  X(double, monotonic_weight, 0.1, "", Range::closed(0.0, 100.0), "monotonicity regularizer")  \
  X(double, validation_fraction, 0.1, "", Range::closed(0.0, 0.5), "scenes held out")          \
  X(double, calibration_fraction, 0.1, "", Range::closed(0.0, 0.5), "scenes for tau_EAC")      \
  X(double, test_fraction, 0.1, "", Range::closed(0.0, 0.5), "scenes for the held-out report") \
  X(std::uint64_t, seed, 1, "", Range::nonNegative(), "splits, initialization, shuffling")
struct TrainSettings {
  TALON_DECLARE_FIELDS(TALON_CRITIC_TRAIN_FIELDS)
  static const Schema<TrainSettings>& schema();
};

/// Everything in config/critic.yaml.
#define TALON_CRITIC_FIELDS(X)                                                  \
  X(FeatureSettings, features, {}, "", Range::unchecked(), "feature map Psi")   \
  X(ScoreSettings, score, {}, "", Range::unchecked(), "energy, score, tau_EAC") \
  X(CostSettings, cost, {}, "", Range::unchecked(), "EAC as grasping cost")     \
  X(LabelSettings, labels, {}, "", Range::unchecked(), "label collection")      \
  X(TrainSettings, train, {}, "", Range::unchecked(), "training of the ensemble")
struct CriticSettings {
  TALON_DECLARE_FIELDS(TALON_CRITIC_FIELDS)
  static const Schema<CriticSettings>& schema();
  /// Throws ConfigError naming @p source and the field.
  void validate(const std::string& source = "<defaults>") const;
};

/// Loads and validates a critic file (absent fields keep their defaults).
CriticSettings loadCriticSettings(const std::string& path);
/// Path of config/critic.yaml.
std::string defaultCriticPath();

}  // namespace talon::critic
