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

#include <nlohmann/json.hpp>

#include <string>

#include "talon/critic/critic.h"
#include "talon/critic/evaluation.h"
#include "talon/critic/labels.h"
#include "talon/critic/settings.h"

namespace talon::train {

/// The three terms of the loss and their weighted sum.
struct CriticLoss {
  double bce = 0.0, pair = 0.0, monotonic = 0.0, total = 0.0;
};
/// The loss of @p logits (N x 3) against @p labels (N x 3) with (complete, failed) row pairs
/// @p pairs, weights from @p s (computed by LibTorch, as in training).
CriticLoss criticLoss(const MatX& logits, const MatX& labels,
                      const std::vector<std::pair<int, int>>& pairs,
                      const critic::TrainSettings& s);

/// What training did, per member.
struct CriticMemberReport {
  int epochs = 0, best_epoch = 0;
  double train_loss = 0.0, validation_loss = 0.0;
  std::vector<double> train_curve, validation_curve;
};

/// Trains the ensemble on rows @p train of (@p features, @p labels), pairs from @p scene,
/// early-stopping on rows @p validation; the standardization comes from the training rows.
/// @p progress (may be empty) gets (member, epoch, max_epochs).
critic::Critic trainCritic(const MatX& features, const MatX& labels, const VecX& scene,
                           const std::vector<int>& train, const std::vector<int>& validation,
                           const critic::TrainSettings& s,
                           const critic::FeatureSettings& feature_settings,
                           std::vector<CriticMemberReport>* report,
                           const std::function<void(int, int, int)>& progress = {});

/// The logits of member @p net for standardized input @p x through LibTorch (evaluation mode):
/// the reference the Eigen critic is tested against.
Vec3 torchCriticForward(const critic::CriticNet& net, const VecX& x);

/// Held-out quality of @p critic on rows @p rows of @p d: AUC and reliability of each head, the
/// score's AUC for completion and its same-scene ranking accuracy.
nlohmann::ordered_json criticQuality(const critic::Critic& critic,
                                     const critic::ScoreSettings& score,
                                     const critic::LabelDataset& d, const std::vector<int>& rows);

/// What `talon train critic` makes.
struct CriticTraining {
  critic::Critic critic;  ///< the ensemble, calibrated, with its provenance
  std::vector<int> train, validation, calibration, test;  ///< the rows of each split
  critic::DeployReplay tau;                               ///< the calibrated deployment replay
  critic::DeployReplay nominal;   ///< the Online nominal alone, for comparison
  nlohmann::ordered_json report;  ///< split sizes, calibration, held-out quality, curves
};

/// Trains the critic on the flown candidates of @p labels (read from @p data_path), split by
/// scene; calibrates tau_EAC on the calibration scenes by replaying the deployment rule with
/// @p max_calls optimizer calls; reports the held-out quality. The feature times are the label
/// file's. @p progress (may be empty) gets (epochs done, epochs at most) over the members.
/// InputError when the file has too few flown candidates or lacks its feature times.
/// One line for people: rows per split, the held-out AUCs and ranking, tau_EAC and what its
/// calibration replay gave.
std::string trainingLine(const CriticTraining& t);

CriticTraining trainCriticOnLabels(const critic::LabelDataset& labels, const std::string& data_path,
                                   const critic::CriticSettings& settings, int max_calls,
                                   const std::function<void(int, int)>& progress = {});

}  // namespace talon::train
