/// @file
/// Splits, held-out quality and the tau_EAC calibration of the critic (no LibTorch): scene
/// splits (no scene in two splits), ROC AUC, reliability diagrams, same-scene ranking accuracy,
/// and the replay of the deployment rule on recorded candidates.
#pragma once

#include <vector>

#include "talon/core/types.h"

namespace talon::critic {

/// Row indices of each split.
struct SceneSplit {
  std::vector<int> train, validation, calibration, test;
};
/// Splits the rows by their scene id (@p scene, one per row): the scenes are shuffled with
/// @p seed and the first fractions go to test, calibration and validation, the rest to train.
SceneSplit splitByScene(const VecX& scene, double validation, double calibration, double test,
                        std::uint64_t seed);

/// Area under the ROC curve of @p score for binary @p label (ties count half); NaN when one
/// class is absent.
double rocAuc(const VecX& score, const VecX& label);

/// One bin of a reliability diagram.
struct ReliabilityBin {
  double lo = 0.0, hi = 0.0;  ///< predicted-probability range
  int count = 0;              ///< rows in the bin
  double predicted = 0.0;     ///< mean predicted probability
  double observed = 0.0;      ///< observed frequency
};
/// @p bins equal-width bins of predicted probability @p p against @p label.
std::vector<ReliabilityBin> reliability(const VecX& p, const VecX& label, int bins = 10);
/// Expected calibration error of the bins (count-weighted |predicted - observed|).
double expectedCalibrationError(const std::vector<ReliabilityBin>& bins);

/// Ranking accuracy over same-scene (complete, failed) pairs.
struct PairRanking {
  long pairs = 0;         ///< pairs
  double accuracy = 0.0;  ///< fraction with score(complete) > score(failed) (ties half)
};
PairRanking pairRanking(const VecX& score, const VecX& complete, const VecX& scene);

/// The deployment rule replayed on recorded candidates: per scene, the candidates of call
/// 0 .. calls - 1 in order; the first with passed and score >= tau is executed.
struct DeployReplay {
  double tau = 0.0;
  int scenes = 0;
  double complete_rate = 0.0;  ///< executed and complete, per scene
  double mean_calls = 0.0;     ///< optimizer calls used
  int unaccepted = 0;          ///< scenes with no accepted candidate (failures)
};
/// Replays @p tau. @p call: the deployment call of each row (-1 when not a deploy candidate).
DeployReplay replayDeployment(double tau, const VecX& score, const VecX& passed,
                              const VecX& complete, const VecX& scene, const VecX& call, int calls);
/// tau_EAC: the threshold that maximizes the replayed complete rate on these rows (the rule
/// documented in config/critic.yaml); among thresholds with the same rate, the lowest (fewest
/// calls). Candidates are the recorded scores of deploy candidates (and -inf).
DeployReplay calibrateTau(const VecX& score, const VecX& passed, const VecX& complete,
                          const VecX& scene, const VecX& call, int calls);

}  // namespace talon::critic
