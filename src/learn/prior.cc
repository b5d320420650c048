#include "talon/learn/prior.h"

#include <fmt/format.h>
#include <algorithm>

#include "talon/core/error.h"
#include "talon/core/parse.h"
#include "talon/core/paths.h"
#include "talon/learn/safetensors.h"
#include "talon/traj/z_layout.h"

namespace talon::learn {

namespace {
// Trained weights are O(1); beyond this bound the prediction overflows to inf.
constexpr ValueRange kWeightRange{-1e6, 1e6, "not a trained prior"};
constexpr ValueRange kNormMeanRange{-kNormMaxMean, kNormMaxMean,
                                    "not a trained prior's normalization"};
constexpr ValueRange kNormSpreadRange{kNormMinSpread, kNormMaxSpread,
                                      "not a trained prior's normalization"};
}  // namespace

TrajectoryPrior::TrajectoryPrior(Mlp mlp, Normalization normalization,
                                 std::map<std::string, std::string> metadata)
    : mlp_(std::move(mlp)),
      normalization_(std::move(normalization)),
      metadata_(std::move(metadata)) {}

VecX TrajectoryPrior::predictNormalized(const VecX& c) const {
  return mlp_.forward(normalization_.normalizeC(c));
}

VecX TrajectoryPrior::predict(const VecX& c) const {
  if (!c.allFinite()) throw InputError("prior: the condition has a non-finite entry");
  VecX z = normalization_.denormalizeZ(predictNormalized(c));
  if (!z.allFinite())
    throw InputError(
        "prior: the prediction is not finite (a condition far outside the training data, or a "
        "model that was not trained)");
  return z;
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
  st.save(path, [](const std::string& written) { load(written); });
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
  if (meta("activation") != "relu")
    throw InputError(path + ": its activation metadata is not the prior's relu");
  const std::vector<int> sizes = parseArchitecture(meta("architecture"));
  // A condition is the start and end (6 numbers) and the task's own entries after them.
  if (sizes.size() < 2 || sizes.front() < 6 || sizes.front() > 64)
    throw InputError(fmt::format(
        "{}: architecture {} does not map a condition (6 numbers and the task's entries)", path,
        meta("architecture")));
  std::vector<Layer> layers;
  for (std::size_t i = 0; i + 1 < sizes.size(); ++i) {
    Layer l;
    l.weight =
        st.read(fmt::format("layers.{}.weight", i), path, sizes[i + 1], sizes[i], kWeightRange);
    l.bias = st.read(fmt::format("layers.{}.bias", i), path, sizes[i + 1], 0, kWeightRange);
    layers.push_back(std::move(l));
  }
  Normalization n;
  n.waypoint_entries = static_cast<int>(parseInteger(
      meta("waypoint_entries"), path + ": metadata waypoint_entries", 0, sizes.back()));
  // The output is a z (traj::ZLayout): 6 numbers per interior waypoint, then one duration per
  // piece. Without a planner (talon.Prior in Python) nothing else would check that the
  // normalization's split is that z's: a wrong one predicts exp() of waypoints as durations.
  const int outputs = sizes.back();
  constexpr int kWaypointDim = traj::ZLayout::kWaypointDim;
  if ((outputs + kWaypointDim) % (kWaypointDim + 1) != 0)
    throw InputError(
        fmt::format("{}: its {} outputs are not a trajectory z ({} numbers per "
                    "waypoint and one duration per piece)",
                    path, outputs, kWaypointDim));
  const int pieces = (outputs + kWaypointDim) / (kWaypointDim + 1);
  if (n.waypoint_entries != outputs - pieces)
    throw InputError(
        fmt::format("{}: metadata waypoint_entries {} is not the waypoint part ({}) "
                    "of a z of {} numbers",
                    path, n.waypoint_entries, outputs - pieces, outputs));
  n.c_mean = st.read("norm.c_mean", path, sizes.front(), 0, kNormMeanRange);
  n.c_std = st.read("norm.c_std", path, sizes.front(), 0, kNormSpreadRange);
  n.u_mean = st.read("norm.u_mean", path, sizes.back(), 0, kNormMeanRange);
  n.u_std = st.read("norm.u_std", path, sizes.back(), 0, kNormSpreadRange);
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
