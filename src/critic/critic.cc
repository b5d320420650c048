#include "talon/critic/critic.h"

#include <fmt/format.h>
#include <algorithm>

#include <cmath>

#include "talon/core/error.h"
#include "talon/core/parse.h"
#include "talon/core/paths.h"
#include "talon/learn/mlp.h"
#include "talon/learn/safetensors.h"

namespace talon::critic {

namespace {
// What a trained critic holds; load() refuses anything else (learn::SafeTensors::read checks the
// shapes first). Weights are O(1) (beyond 1e6 the logits overflow); the features are metres,
// seconds, m/s and degrees-scale errors, standardized by spreads the trainer floors above 1e-9;
// tau_EAC is a log-probability threshold, the range of score.tau.
constexpr learn::ValueRange kWeightRange{-1e6, 1e6, "not a trained critic"};
constexpr learn::ValueRange kFeatureMeanRange{-1e4, 1e4, "not a trained critic's standardization"};
constexpr learn::ValueRange kFeatureSpreadRange{1e-9, 1e4,
                                                "not a trained critic's standardization"};
constexpr learn::ValueRange kTauRange{-1e3, 0.0, "score.tau's range"};
}  // namespace

namespace {
double sigmoid(double x) {
  return x >= 0.0 ? 1.0 / (1.0 + std::exp(-x)) : std::exp(x) / (1.0 + std::exp(x));
}
double softplus(double x) {
  return x > 30.0 ? x : std::log1p(std::exp(x));
}
}  // namespace

HeadNames headNames(scene::TaskKind task) {
  const auto events = scene::taskEventNames(task);
  HeadNames names;
  for (int h = 0; h < kHeads; ++h)
    names[h] = events[h];
  return names;
}

HeadNames parseHeadNames(const std::string& text, const std::string& what) {
  HeadNames names;
  std::size_t from = 0;
  for (int h = 0; h < kHeads; ++h) {
    const std::size_t comma = text.find(',', from);
    if ((h + 1 < kHeads) == (comma == std::string::npos))
      throw InputError(
          fmt::format("{}: '{}' is not {} comma-separated event names", what, text, kHeads));
    names[h] = text.substr(from, comma == std::string::npos ? std::string::npos : comma - from);
    if (names[h].empty())
      throw InputError(fmt::format("{}: '{}' has an empty event name", what, text));
    from = comma + 1;
  }
  return names;
}

std::string headNamesText(const HeadNames& names) {
  std::string text;
  for (int h = 0; h < kHeads; ++h)
    text += (h ? "," : "") + names[h];
  return text;
}

HeadNames Critic::heads() const {
  const auto it = metadata_.find("heads");
  return it == metadata_.end() ? headNames(scene::TaskKind::kGrasp)
                               : parseHeadNames(it->second, "critic metadata heads");
}

double CriticEvaluation::probability(Head h) const {
  return sigmoid(conservative[index(h)]);
}

CriticNet::CriticNet(std::vector<CriticLayer> layers) : layers_(std::move(layers)) {
  if (layers_.empty()) throw InputError("critic network: no layers");
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    const CriticLayer& l = layers_[i];
    const bool hidden = i + 1 < layers_.size();
    if (l.bias.size() != l.weight.rows() ||
        (i > 0 && l.weight.cols() != layers_[i - 1].weight.rows()))
      throw InputError(fmt::format("critic network: layer {} sizes do not chain", i));
    if (hidden && (l.norm_gain.size() != l.weight.rows() || l.norm_bias.size() != l.weight.rows()))
      throw InputError(fmt::format("critic network: layer {} lacks its LayerNorm", i));
    if (!hidden && (l.norm_gain.size() != 0 || l.weight.rows() != kHeads))
      throw InputError("critic network: the output layer must be linear with 3 logits");
  }
}

std::string CriticNet::architecture() const {
  std::string s = std::to_string(inputSize());
  for (const CriticLayer& l : layers_)
    s += "-" + std::to_string(l.weight.rows());
  return s;
}

long CriticNet::parameterCount() const {
  long n = 0;
  for (const CriticLayer& l : layers_)
    n += l.weight.size() + l.bias.size() + l.norm_gain.size() + l.norm_bias.size();
  return n;
}

Vec3 CriticNet::forward(const VecX& x) const {
  Cache unused;
  return forward(x, &unused);
}

Vec3 CriticNet::forward(const VecX& x, Cache* cache) const {
  const std::size_t n = layers_.size();
  cache->xhat.resize(n - 1);
  cache->act_in.resize(n - 1);
  cache->inv.resize(n - 1);
  VecX h = x;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const CriticLayer& l = layers_[i];
    VecX& a = cache->act_in[i];
    a.noalias() = l.weight * h;
    a += l.bias;
    const double mean = a.mean();
    cache->inv[i] = 1.0 / std::sqrt((a.array() - mean).square().mean() + kNormEps);
    cache->xhat[i] = (a.array() - mean) * cache->inv[i];
    a = (cache->xhat[i].array() * l.norm_gain.array() + l.norm_bias.array()).matrix();
    h = a.array() / (1.0 + (-a.array()).exp());
  }
  return layers_.back().weight * h + layers_.back().bias;
}

VecX CriticNet::backward(const Cache& cache, const Vec3& grad_logits) const {
  VecX g = layers_.back().weight.transpose() * grad_logits;
  for (std::size_t i = layers_.size() - 1; i-- > 0;) {
    const CriticLayer& l = layers_[i];
    const Eigen::ArrayXd& a = cache.act_in[i].array();
    const Eigen::ArrayXd s = 1.0 / (1.0 + (-a).exp());
    const Eigen::ArrayXd gx = g.array() * s * (1.0 + a * (1.0 - s)) * l.norm_gain.array();
    const Eigen::ArrayXd& xh = cache.xhat[i].array();
    const VecX ga = (cache.inv[i] * (gx - gx.mean() - xh * (gx * xh).mean())).matrix();
    g.noalias() = l.weight.transpose() * ga;
  }
  return g;
}

Critic::Critic(std::vector<CriticNet> members, VecX feature_mean, VecX feature_std,
               FeatureSettings features, std::map<std::string, std::string> metadata)
    : members_(std::move(members)),
      mean_(std::move(feature_mean)),
      std_(std::move(feature_std)),
      features_(features),
      metadata_(std::move(metadata)) {
  if (members_.empty()) throw InputError("critic: no ensemble members");
  for (const CriticNet& m : members_)
    if (m.inputSize() != mean_.size() || std_.size() != mean_.size())
      throw InputError("critic: member input sizes and the standardization differ");
  if ((std_.array() <= 0.0).any() || !std_.allFinite() || !mean_.allFinite())
    throw InputError("critic: the feature standardization has non-positive or non-finite entries");
}

double conservativeEnergy(const Vec3& l, const ScoreSettings& s, Vec3* grad) {
  double e = 0.0;
  for (int h = 0; h < kHeads; ++h) {
    const double u = (s.margins[h] - l[h]) / s.temperature;
    e += s.weights[h] * s.temperature * softplus(u);
    if (grad != nullptr) (*grad)[h] = -s.weights[h] * sigmoid(u);
  }
  return e;
}

CriticEvaluation Critic::evaluate(const VecX& psi, const ScoreSettings& score,
                                  bool gradient) const {
  TALON_DEMAND(psi.size() == mean_.size(), "Critic::evaluate: feature size differs");
  CriticEvaluation r;
  const VecX x = (psi - mean_).cwiseQuotient(std_);
  const int k = static_cast<int>(members_.size());
  r.logits.resize(k);
  std::vector<CriticNet::Cache> caches(k);
  for (int i = 0; i < k; ++i)
    r.logits[i] = members_[i].forward(x, &caches[i]);
  for (const Vec3& l : r.logits)
    r.mean += l / k;
  for (const Vec3& l : r.logits)
    r.spread += (l - r.mean).cwiseAbs2() / k;
  r.spread = r.spread.cwiseSqrt();
  r.conservative = r.mean - score.beta * r.spread;
  Vec3 de_dl = Vec3::Zero();
  r.energy = conservativeEnergy(r.conservative, score, gradient ? &de_dl : nullptr);
  r.score = -r.energy;
  if (!gradient) return r;
  // dE/dl_ih = dE/dl~_h (1/K - beta (l_ih - mu_h) / (K sigma_h)).
  VecX gx = VecX::Zero(x.size());
  for (int i = 0; i < k; ++i) {
    Vec3 g;
    for (int h = 0; h < kHeads; ++h) {
      const double dsigma =
          r.spread[h] > 1e-12 ? (r.logits[i][h] - r.mean[h]) / (k * r.spread[h]) : 0.0;
      g[h] = de_dl[h] * (1.0 / k - score.beta * dsigma);
    }
    gx += members_[i].backward(caches[i], g);
  }
  r.energy_gradient = gx.cwiseQuotient(std_);
  return r;
}

MatX Critic::memberLogits(const VecX& psi) const {
  const VecX x = (psi - mean_).cwiseQuotient(std_);
  MatX out(members_.size(), kHeads);
  for (std::size_t i = 0; i < members_.size(); ++i)
    out.row(i) = members_[i].forward(x).transpose();
  return out;
}

namespace {
// The metadata keys of CriticCalibration, written by save() and read by load().
constexpr const char* kTauKey = "tau_eac";
constexpr const char* kRuleKey = "tau_rule";
constexpr const char* kRateKey = "calibration_complete_rate";
constexpr const char* kCallsKey = "calibration_mean_calls";
}  // namespace

double Critic::threshold(const ScoreSettings& score) const {
  if (!score.calibrated_tau) return score.tau;
  if (!calibration_.calibrated())
    throw InputError(
        "critic: the model has no calibrated tau_eac (set score.calibrated_tau: false)");
  return calibration_.tau_eac;
}

void Critic::save(const std::string& path) const {
  learn::SafeTensors st;
  st.metadata = metadata_;
  st.metadata["format"] = "talon-critic-1";
  st.metadata["architecture"] = members_.front().architecture();
  st.metadata["members"] = std::to_string(members_.size());
  st.metadata["activation"] = "layernorm-silu";
  st.metadata["project_version"] = TALON_VERSION;
  st.metadata["pre_offset_s"] = fmt::format("{:.17g}", features_.pre_offset_s);
  st.metadata["post_offset_s"] = fmt::format("{:.17g}", features_.post_offset_s);
  if (calibration_.calibrated()) {
    st.metadata[kTauKey] = fmt::format("{:.17g}", calibration_.tau_eac);
    st.metadata[kRuleKey] = calibration_.rule;
    if (std::isfinite(calibration_.complete_rate))
      st.metadata[kRateKey] = fmt::format("{:.6f}", calibration_.complete_rate);
    if (std::isfinite(calibration_.mean_calls))
      st.metadata[kCallsKey] = fmt::format("{:.4f}", calibration_.mean_calls);
  }
  for (std::size_t m = 0; m < members_.size(); ++m)
    for (std::size_t i = 0; i < members_[m].layers().size(); ++i) {
      const CriticLayer& l = members_[m].layers()[i];
      const std::string p = fmt::format("members.{}.layers.{}.", m, i);
      st.tensors[p + "weight"] = learn::Tensor::fromMatrix(l.weight);
      st.tensors[p + "bias"] = learn::Tensor::fromVector(l.bias);
      if (l.norm_gain.size() > 0) {
        st.tensors[p + "norm_weight"] = learn::Tensor::fromVector(l.norm_gain);
        st.tensors[p + "norm_bias"] = learn::Tensor::fromVector(l.norm_bias);
      }
    }
  st.tensors["features.mean"] = learn::Tensor::fromVector(mean_);
  st.tensors["features.std"] = learn::Tensor::fromVector(std_);
  st.save(path, [](const std::string& written) { load(written); });
}

Critic Critic::load(const std::string& path) {
  const learn::SafeTensors st = learn::SafeTensors::load(path);
  auto meta = [&](const std::string& key) {
    const auto it = st.metadata.find(key);
    if (it == st.metadata.end()) throw InputError(path + ": critic metadata lacks '" + key + "'");
    return it->second;
  };
  if (meta("format") != "talon-critic-1")
    throw InputError(path + ": not a Talon critic (format '" + meta("format") + "')");
  const std::vector<int> sizes = learn::parseArchitecture(meta("architecture"));
  if (sizes.size() < 3 || sizes.back() != kHeads)
    throw InputError(
        fmt::format("{}: architecture {} is not a critic (>= 1 hidden layer, 3 logits)", path,
                    meta("architecture")));
  const int members =
      static_cast<int>(parseInteger(meta("members"), path + ": metadata members", 1, 64));
  // The file holds exactly the members it declares, with the activation this code computes.
  if (st.tensors.count(fmt::format("members.{}.layers.0.weight", members)) != 0)
    throw InputError(fmt::format(
        "{}: holds a member 'members.{}' beyond its metadata's {} (members.0 to members.{})", path,
        members, members, members - 1));
  if (meta("activation") != "layernorm-silu")
    throw InputError(path + ": its activation metadata is not the critic's layernorm-silu");
  std::vector<CriticNet> nets;
  for (int m = 0; m < members; ++m) {
    std::vector<CriticLayer> layers;
    for (std::size_t i = 0; i + 1 < sizes.size(); ++i) {
      const std::string p = fmt::format("members.{}.layers.{}.", m, i);
      CriticLayer l;
      l.weight = st.read(p + "weight", path, sizes[i + 1], sizes[i], kWeightRange);
      l.bias = st.read(p + "bias", path, sizes[i + 1], 0, kWeightRange);
      if (i + 2 < sizes.size()) {
        l.norm_gain = st.read(p + "norm_weight", path, sizes[i + 1], 0, kWeightRange);
        l.norm_bias = st.read(p + "norm_bias", path, sizes[i + 1], 0, kWeightRange);
      }
      layers.push_back(std::move(l));
    }
    try {
      nets.emplace_back(std::move(layers));
    } catch (const InputError& e) {
      throw InputError(path + ": " + e.what());
    }
  }
  FeatureSettings f;
  f.pre_offset_s = parseReal(meta("pre_offset_s"), path + ": metadata pre_offset_s");
  f.post_offset_s = parseReal(meta("post_offset_s"), path + ": metadata post_offset_s");
  FeatureSettings::schema().validate(f, path + " (feature settings)");  // ConfigError
  const VecX mean = st.read("features.mean", path, sizes.front(), 0, kFeatureMeanRange);
  const VecX std = st.read("features.std", path, sizes.front(), 0, kFeatureSpreadRange);
  std::map<std::string, std::string> metadata = st.metadata;
  CriticCalibration calibration;
  auto take = [&](const char* key, auto parse) {
    const auto it = metadata.find(key);
    if (it == metadata.end()) return;
    parse(it->second, path + ": metadata " + key);
    metadata.erase(it);
  };
  take(kTauKey, [&](const std::string& v, const std::string& what) {
    calibration.tau_eac = parseReal(v, what, kTauRange.lo, kTauRange.hi);
  });
  take(kRuleKey, [&](const std::string& v, const std::string&) { calibration.rule = v; });
  take(kRateKey, [&](const std::string& v, const std::string& what) {
    calibration.complete_rate = parseReal(v, what, 0.0, 1.0);
  });
  take(kCallsKey, [&](const std::string& v, const std::string& what) {
    calibration.mean_calls = parseReal(v, what, 0.0, 64.0);
  });
  if (const auto it = metadata.find("heads"); it != metadata.end())
    parseHeadNames(it->second, path + ": metadata heads");
  try {
    Critic c(std::move(nets), mean, std, f, std::move(metadata));
    c.setCalibration(calibration);
    return c;
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
}

std::string defaultCriticModelPath() {
  return dataPath("models/critic.safetensors");
}

}  // namespace talon::critic
