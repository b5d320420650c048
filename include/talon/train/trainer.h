/// @file
/// LibTorch training of the trajectory prior (kept in one translation unit: LibTorch headers
/// cost ~40 s each to compile). Offline Supervised Learning (`eq:offline_supervision_loss`):
/// MSE between f(N_c(c)) and N_z(u*) with Adam, weight decay, mini-batches, a validation
/// split and early stopping; the result is exported to the Eigen MLP used at run time.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "talon/learn/prior.h"
#include "talon/traj/z_layout.h"

namespace talon::train {

/// Settings of prior training (defaults: the paper's).
struct PriorTrainSettings {
  std::vector<int> hidden{256, 512, 256};  ///< hidden layer sizes
  double dropout = 0.05;                   ///< after each hidden layer
  double learning_rate = 3e-4;             ///< Adam
  double weight_decay = 1e-6;              ///< Adam (L2)
  int batch_size = 256;                    ///< mini-batch
  int max_epochs = 400;                    ///< epoch limit
  int patience = 25;                       ///< early stopping on the validation loss
  double validation_fraction = 0.1;        ///< held out, >= 0
  std::uint64_t seed = 1;                  ///< initialization, shuffling, dropout
  int threads = 2;                         ///< LibTorch intra-op threads
};

/// What training did.
struct PriorTrainReport {
  int epochs = 0;                ///< epochs run
  int best_epoch = 0;            ///< epoch of the kept weights
  double train_loss = 0.0;       ///< MSE (normalized units) at the best epoch
  double validation_loss = 0.0;  ///< MSE on the held-out rows at the best epoch
  std::vector<double> train_curve, validation_curve;  ///< per epoch
};

/// Throws ConfigError naming the field when @p s cannot train (0 epochs, NaN rates, ...).
void checkTrainSettings(const PriorTrainSettings& s);

/// Trains a prior from scratch on (c, z) rows laid out as @p layout; @p progress (may be empty)
/// gets (epoch, max). InputError, before any training, when the rows are not that layout's
/// (width, positive durations), not finite, beyond the range a normalization holds
/// (learn::kNormMaxMean), or give a normalization outside its range (Normalization::validate).
learn::TrajectoryPrior trainPrior(const MatX& conditions, const MatX& z,
                                  const traj::ZLayout& layout, const PriorTrainSettings& settings,
                                  PriorTrainReport* report,
                                  const std::function<void(int, int)>& progress = {});

/// Regression updates of an existing prior on (c, z) rows in its own normalization (Online
/// Evolution's replay updates): @p steps mini-batches of @p batch_size drawn with @p seed,
/// Adam with @p learning_rate and @p weight_decay (fresh moments). Returns the updated prior.
learn::TrajectoryPrior updatePrior(const learn::TrajectoryPrior& prior, const MatX& conditions,
                                   const MatX& z, int steps, int batch_size, double learning_rate,
                                   double weight_decay, double dropout, std::uint64_t seed,
                                   int threads = 2);

/// Evaluates @p mlp through LibTorch (evaluation mode) for input @p x: the reference the Eigen
/// MLP is tested against.
VecX torchForward(const learn::Mlp& mlp, const VecX& x);

}  // namespace talon::train
