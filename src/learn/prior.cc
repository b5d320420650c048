#include "talon/learn/prior.h"

#include <fmt/format.h>
#include <algorithm>

#include "talon/core/error.h"
#include "talon/core/parse.h"
#include "talon/core/paths.h"
#include "talon/learn/safetensors.h"

namespace talon::learn {

TrajectoryPrior::TrajectoryPrior(Mlp mlp, Normalization normalization,
                                 std::map<std::string, std::string> metadata)
    : mlp_(std::move(mlp)),
      normalization_(std::move(normalization)),
      metadata_(std::move(metadata)) {}

VecX TrajectoryPrior::predictNormalized(const VecX& c) const {
  return mlp_.forward(normalization_.normalizeC(c));
}

VecX TrajectoryPrior::predict(const VecX& c) const {
  return normalization_.denormalizeZ(predictNormalized(c));
}

void TrajectoryPrior::save(const std::string& path) const {
  SafeTensors st;
  st.metadata = metadata_;
  st.metadata["format"] = "talon-prior-1";
  st.metadata["architecture"] = mlp_.architecture();
  st.metadata["activation"] = "relu";
  st.metadata["project_version"] = TALON_VERSION;
  st.metadata["waypoint_entries"] = std::to_string(normalization_.waypoint_entries);
  for (std::size_t i = 0; i < mlp_.layers().size(); ++i) {
    st.tensors[fmt::format("layers.{}.weight", i)] = Tensor::fromMatrix(mlp_.layers()[i].weight);
    st.tensors[fmt::format("layers.{}.bias", i)] = Tensor::fromVector(mlp_.layers()[i].bias);
  }
  st.tensors["norm.c_mean"] = Tensor::fromVector(normalization_.c_mean);
  st.tensors["norm.c_std"] = Tensor::fromVector(normalization_.c_std);
  st.tensors["norm.u_mean"] = Tensor::fromVector(normalization_.u_mean);
  st.tensors["norm.u_std"] = Tensor::fromVector(normalization_.u_std);
  st.save(path);
}

TrajectoryPrior TrajectoryPrior::load(const std::string& path) {
  const SafeTensors st = SafeTensors::load(path);
  auto meta = [&](const std::string& key) {
    const auto it = st.metadata.find(key);
    if (it == st.metadata.end()) throw InputError(path + ": model metadata lacks '" + key + "'");
    return it->second;
  };
  if (meta("format") != "talon-prior-1")
    throw InputError(path + ": not a Talon trajectory prior (format '" + meta("format") + "')");
  const std::vector<int> sizes = parseArchitecture(meta("architecture"));
  if (sizes.size() < 2 || sizes.front() != 6)
    throw InputError(fmt::format("{}: architecture {} does not map the 6 condition numbers", path,
                                 meta("architecture")));
  std::vector<Layer> layers;
  for (std::size_t i = 0; i + 1 < sizes.size(); ++i) {
    Layer l;
    l.weight = st.at(fmt::format("layers.{}.weight", i), path).matrix();
    l.bias = st.at(fmt::format("layers.{}.bias", i), path).matrix();
    if (l.weight.rows() != sizes[i + 1] || l.weight.cols() != sizes[i] ||
        l.bias.size() != sizes[i + 1])
      throw InputError(fmt::format("{}: layer {} is {}x{}, the architecture {} says {}x{}", path, i,
                                   l.weight.rows(), l.weight.cols(), meta("architecture"),
                                   sizes[i + 1], sizes[i]));
    if (!l.weight.allFinite() || !l.bias.allFinite())
      throw InputError(fmt::format("{}: layer {} has non-finite weights", path, i));
    // Trained weights are O(1); beyond this bound the prediction overflows to inf.
    constexpr double kMaxWeight = 1e6;
    const double largest = std::max(l.weight.size() ? l.weight.cwiseAbs().maxCoeff() : 0.0,
                                    l.bias.size() ? l.bias.cwiseAbs().maxCoeff() : 0.0);
    if (largest > kMaxWeight)
      throw InputError(
          fmt::format("{}: layer {} has a weight of magnitude {:.3g} (> {:g}: not a trained prior)",
                      path, i, largest, kMaxWeight));
    layers.push_back(std::move(l));
  }
  Normalization n;
  n.waypoint_entries = static_cast<int>(parseInteger(
      meta("waypoint_entries"), path + ": metadata waypoint_entries", 0, sizes.back()));
  n.c_mean = st.at("norm.c_mean", path).matrix();
  n.c_std = st.at("norm.c_std", path).matrix();
  n.u_mean = st.at("norm.u_mean", path).matrix();
  n.u_std = st.at("norm.u_std", path).matrix();
  if (n.c_mean.size() != sizes.front() || n.c_std.size() != sizes.front() ||
      n.u_mean.size() != sizes.back() || n.u_std.size() != sizes.back())
    throw InputError(path + ": normalization sizes do not match the architecture");
  if (!n.c_mean.allFinite() || !n.u_mean.allFinite() || !n.c_std.allFinite() ||
      !n.u_std.allFinite())
    throw InputError(path + ": normalization has non-finite values");
  if ((n.c_std.array() <= 0.0).any() || (n.u_std.array() <= 0.0).any())
    throw InputError(path + ": normalization has non-positive standard deviations");
  TrajectoryPrior prior(Mlp(std::move(layers)), n, st.metadata);
  return prior;
}

std::string defaultOnlinePriorPath() {
  return dataPath("models/prior-online.safetensors");
}

std::string defaultOfflinePriorPath() {
  return dataPath("models/prior-offline.safetensors");
}

}  // namespace talon::learn
