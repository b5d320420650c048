/// @file
/// LibTorch training of the Execution-Aware Critic (`eq:eac_training_loss`), in the training
/// library's one LibTorch translation unit (trainer.cc):
/// \f[ L = \sum_h \mathrm{BCE}(\ell_h, y_h) + w_{pair}\,E[\mathrm{softplus}(-(\ell^c_{j+} -
///     \ell^c_{j-}))] + w_{mono}\,E[\mathrm{relu}(\ell_{lift} - \ell_{contact}) +
///     \mathrm{relu}(\ell_{complete} - \ell_{lift})] \f]
/// (BCE: mean over rows for each head, summed over the heads; pairs: every (complete, failed)
/// pair of candidates of one scene inside a mini-batch, which holds whole scenes). Each member
/// is a 90-64-32-3 network (LayerNorm, SiLU, dropout), trained with AdamW, gradient-norm clipping
/// and early stopping on the validation loss; the result is exported to the Eigen critic.
#pragma once

#include <functional>
#include <utility>
#include <vector>

#include "talon/critic/critic.h"
#include "talon/critic/settings.h"

namespace talon::critic {

/// The three terms of the loss and their weighted sum.
struct CriticLoss {
  double bce = 0.0, pair = 0.0, monotonic = 0.0, total = 0.0;
};
/// The loss of @p logits (N x 3) against @p labels (N x 3) with (complete, failed) row pairs
/// @p pairs, weights from @p s (computed by LibTorch, as in training).
CriticLoss criticLoss(const MatX& logits, const MatX& labels,
                      const std::vector<std::pair<int, int>>& pairs, const TrainSettings& s);

/// What training did, per member.
struct CriticMemberReport {
  int epochs = 0, best_epoch = 0;
  double train_loss = 0.0, validation_loss = 0.0;
  std::vector<double> train_curve, validation_curve;
};

/// Trains the ensemble on rows @p train of (@p features, @p labels), pairs from @p scene,
/// early-stopping on rows @p validation; the standardization comes from the training rows.
/// @p progress (may be empty) gets (member, epoch, max_epochs).
Critic trainCritic(const MatX& features, const MatX& labels, const VecX& scene,
                   const std::vector<int>& train, const std::vector<int>& validation,
                   const TrainSettings& s, const FeatureSettings& feature_settings,
                   std::vector<CriticMemberReport>* report,
                   const std::function<void(int, int, int)>& progress = {});

/// The logits of member @p net for standardized input @p x through LibTorch (evaluation mode):
/// the reference the Eigen critic is tested against.
Vec3 torchCriticForward(const CriticNet& net, const VecX& x);

}  // namespace talon::critic
