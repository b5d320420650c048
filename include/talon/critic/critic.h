/// @file
/// The Execution-Aware Critic at run time (Eigen; LibTorch only trains it): an ensemble of K
/// networks h_phi (`eq:eac_logits`), each Linear -> LayerNorm -> SiLU per hidden layer and a
/// linear head of three logits (contact, lift, complete), on standardized features Psi. The
/// conservative logits l~_h = mu_h - beta sigma_h (`eq:eac_conservative_logit`; mean and
/// population standard deviation over the members), the energy
/// \f$ E = \sum_h w_h T\,\mathrm{softplus}((m_h - \tilde\ell_h)/T) \f$ (`eq:eac_energy`) and the
/// score s = -E (`eq:eac_score`), each with its gradient with respect to the features.
/// Stored as safetensors with its feature settings, standardization, tau_EAC and provenance.
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "talon/core/types.h"
#include "talon/critic/settings.h"
#include "talon/scene/task.h"

namespace talon::critic {

/// The three execution checks (`eq:eac_labels`), in the order of the logits and labels: the
/// task's events (scene::taskEventNames; the grasp's contact, lift, complete), each implied by
/// the next; the last one is the task's success.
enum class Head { kFirst, kSecond, kComplete };
/// Number of checks.
constexpr int kHeads = scene::kTaskEvents;
/// The index of @p h in logits and label columns.
constexpr int index(Head h) {
  return static_cast<int>(h);
}
/// The names of the heads: the events a critic was trained on.
using HeadNames = std::array<std::string, kHeads>;
/// The events of @p task as head names.
HeadNames headNames(scene::TaskKind task);
/// Reads "a,b,c" (three non-empty names); InputError naming @p what otherwise.
HeadNames parseHeadNames(const std::string& text, const std::string& what);
/// "a,b,c".
std::string headNamesText(const HeadNames& names);

/// One layer: y = W x + b, then (hidden layers) LayerNorm with gain and bias, then SiLU.
struct CriticLayer {
  MatX weight;     ///< (out x in)
  VecX bias;       ///< (out)
  VecX norm_gain;  ///< LayerNorm weight (out); empty for the output layer
  VecX norm_bias;  ///< LayerNorm bias (out); empty for the output layer
};

/// One ensemble member (evaluation mode: dropout is absent).
class CriticNet {
 public:
  /// LayerNorm's epsilon (LibTorch's default).
  static constexpr double kNormEps = 1e-5;
  CriticNet() = default;
  /// Throws InputError if the sizes do not chain or the output is not three logits.
  explicit CriticNet(std::vector<CriticLayer> layers);
  /// Logits for standardized features @p x.
  Vec3 forward(const VecX& x) const;
  /// What the backward pass needs from the forward pass (per hidden layer).
  struct Cache {
    std::vector<VecX> xhat, act_in;  ///< normalized pre-activation, SiLU input
    std::vector<double> inv;         ///< 1 / sigma of LayerNorm
  };
  /// Logits, keeping the activations in @p cache for backward().
  Vec3 forward(const VecX& x, Cache* cache) const;
  /// (d logits / d x)^T @p grad_logits at the forward pass of @p cache.
  VecX backward(const Cache& cache, const Vec3& grad_logits) const;
  const std::vector<CriticLayer>& layers() const { return layers_; }
  int inputSize() const { return layers_.empty() ? 0 : static_cast<int>(layers_[0].weight.cols()); }
  /// "90-64-32-3".
  std::string architecture() const;
  /// Trainable parameters (8,195 for 90-64-32-3).
  long parameterCount() const;

 private:
  std::vector<CriticLayer> layers_;
};

/// The critic's verdict on one feature vector.
struct CriticEvaluation {
  std::vector<Vec3> logits;          ///< per member
  Vec3 mean = Vec3::Zero();          ///< mu_h
  Vec3 spread = Vec3::Zero();        ///< sigma_h
  Vec3 conservative = Vec3::Zero();  ///< l~_h
  double energy = 0.0;               ///< E_EAC
  double score = 0.0;                ///< s = -E
  VecX energy_gradient;              ///< dE/dPsi (when requested)
  /// sigmoid(l~_h): the conservative probability of check @p h.
  double probability(Head h) const;
};

/// How tau_EAC was calibrated (`talon train critic`, stored in the model file).
struct CriticCalibration {
  double tau_eac = std::numeric_limits<double>::quiet_NaN();  ///< accept when s >= tau_EAC
  std::string rule;                                           ///< how it was chosen
  /// The deployment rule replayed on the calibration scenes with this threshold: its complete
  /// rate and mean optimizer calls.
  double complete_rate = std::numeric_limits<double>::quiet_NaN();
  double mean_calls = std::numeric_limits<double>::quiet_NaN();
  /// A threshold was calibrated.
  bool calibrated() const { return std::isfinite(tau_eac); }
};

/// The ensemble with its feature standardization.
class Critic {
 public:
  Critic() = default;
  Critic(std::vector<CriticNet> members, VecX feature_mean, VecX feature_std,
         FeatureSettings features, std::map<std::string, std::string> metadata = {});

  /// Evaluates features @p psi with @p score settings; @p gradient: also dE/dPsi.
  CriticEvaluation evaluate(const VecX& psi, const ScoreSettings& score, bool gradient) const;
  /// Per-member logits of features @p psi (K x 3).
  MatX memberLogits(const VecX& psi) const;
  /// tau_EAC to use under @p score: the calibrated one or score.tau (InputError when the score
  /// settings ask for a calibration the model does not have).
  double threshold(const ScoreSettings& score) const;
  /// The calibration of tau_EAC (not calibrated() for an uncalibrated model).
  const CriticCalibration& calibration() const { return calibration_; }
  void setCalibration(const CriticCalibration& c) { calibration_ = c; }

  /// Saves to safetensors (metadata: format, architecture, members, feature settings).
  void save(const std::string& path) const;
  /// Loads and checks a critic file; throws InputError naming the file and the problem.
  static Critic load(const std::string& path);

  const std::vector<CriticNet>& members() const { return members_; }
  const VecX& featureMean() const { return mean_; }
  const VecX& featureStd() const { return std_; }
  /// The feature times the critic was trained with (the deployed map uses these).
  const FeatureSettings& features() const { return features_; }
  int inputSize() const { return static_cast<int>(mean_.size()); }
  /// The events its heads judge: metadata "heads"; a file without it predates other tasks and
  /// judges the grasp's.
  HeadNames heads() const;
  /// Provenance strings (data hash, seed, split, command, ...; the calibration apart).
  std::map<std::string, std::string>& metadata() { return metadata_; }
  const std::map<std::string, std::string>& metadata() const { return metadata_; }

 private:
  CriticCalibration calibration_;
  std::vector<CriticNet> members_;
  VecX mean_, std_;
  FeatureSettings features_;
  std::map<std::string, std::string> metadata_;
};

/// E and dE/dl~ for conservative logits @p l (the energy of `eq:eac_energy`).
double conservativeEnergy(const Vec3& l, const ScoreSettings& s, Vec3* grad = nullptr);

/// Path of the shipped critic, models/critic.safetensors.
std::string defaultCriticModelPath();

}  // namespace talon::critic
