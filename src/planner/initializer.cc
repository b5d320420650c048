#include "talon/planner/initializer.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>

#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/json_error.h"

namespace talon::planner {

namespace {
double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void checkPrior(const learn::TrajectoryPrior& prior, const traj::ZLayout& layout,
                int condition_size, const std::string& what) {
  const learn::Mlp& mlp = prior.mlp();
  if (mlp.inputSize() != condition_size || mlp.outputSize() != layout.size())
    throw InputError(fmt::format(
        "{}: the model maps {} inputs to {} outputs; the planner needs {} -> {} ({} pieces; a "
        "condition of this task has {} numbers)",
        what, mlp.inputSize(), mlp.outputSize(), condition_size, layout.size(), layout.pieces(),
        condition_size));
  if (prior.normalization().waypoint_entries != layout.waypointEntries())
    throw InputError(fmt::format("{}: normalization has {} waypoint entries, the planner {}", what,
                                 prior.normalization().waypoint_entries, layout.waypointEntries()));
}
}  // namespace

InitResult givenGuess(const VecX& z, const std::string& method) {
  InitResult r;
  r.ok = true;
  r.method = method;
  r.z = z;
  return r;
}

HeuristicInitializer::HeuristicInitializer(const robot::RobotParams& robot,
                                           const scene::Scene& scene,
                                           const init::HeuristicSettings& settings,
                                           const traj::ZLayout& layout)
    : scene_(scene), heuristic_(robot, scene, settings, layout) {}

InitResult HeuristicInitializer::initialize(const scene::Condition& c, Rng*) const {
  const init::HeuristicResult h = heuristic_.initialize(scene_.localToWorld(c.start_local_m),
                                                        scene_.localToWorld(c.end_local_m), c.task);
  InitResult r;
  r.ok = h.ok;
  r.method = name();
  r.message = h.message;
  r.z = h.z;
  r.path_W = h.path_W;
  r.init_ms = h.init_ms;
  return r;
}

PriorInitializer::PriorInitializer(const std::string& path, const traj::ZLayout& layout,
                                   int condition_size, std::string name)
    : name_(std::move(name)) {
  const auto t0 = std::chrono::steady_clock::now();
  prior_ = std::make_shared<const learn::TrajectoryPrior>(learn::TrajectoryPrior::load(path));
  load_ms_ = msSince(t0);
  checkPrior(*prior_, layout, condition_size, path);
}

PriorInitializer::PriorInitializer(learn::TrajectoryPrior prior, const traj::ZLayout& layout,
                                   int condition_size, std::string name)
    : prior_(std::make_shared<const learn::TrajectoryPrior>(std::move(prior))),
      name_(std::move(name)) {
  checkPrior(*prior_, layout, condition_size, "prior");
}

PriorInitializer PriorInitializer::withOffset(const VecX& delta, std::string name) const {
  TALON_DEMAND(delta.size() == 0 || delta.size() == prior_->mlp().outputSize(),
               "PriorInitializer: offset size");
  PriorInitializer p = *this;
  p.offset_ = delta;
  p.name_ = std::move(name);
  p.load_ms_ = 0.0;
  return p;
}

InitResult PriorInitializer::fromNormalized(VecX u_hat, std::string method) const {
  InitResult r;
  r.method = std::move(method);
  r.u_hat = std::move(u_hat);
  r.z = prior_->normalization().denormalizeZ(r.u_hat);
  r.ok = r.z.allFinite();
  if (!r.ok) r.message = "the prior predicted non-finite values";
  return r;
}

InitResult PriorInitializer::initialize(const scene::Condition& c, Rng*) const {
  const auto t0 = std::chrono::steady_clock::now();
  VecX u_hat = prior_->predictNormalized(c.vector());
  if (offset_.size() > 0) u_hat += offset_;
  InitResult r = fromNormalized(std::move(u_hat), name_);
  r.init_ms = msSince(t0);
  return r;
}

InitResult FixedInitializer::initialize(const scene::Condition&, Rng*) const {
  return givenGuess(z_, name_);
}

namespace {
VecX readZ(const std::string& path, const traj::ZLayout& layout) {
  nlohmann::json j;
  try {
    j = parseJson(readFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not valid JSON (" + jsonError(e) + ")");
  }
  if (!j.is_object() || !j.contains("z") || !j["z"].is_array())
    throw InputError(path +
                     ": no \"z\" array (an initialization must hold z, as talon plan writes it)");
  const nlohmann::json& zj = j["z"];
  if (static_cast<int>(zj.size()) != layout.size())
    throw InputError(
        fmt::format("{}: \"z\" has {} entries, expected {}", path, zj.size(), layout.size()));
  VecX z(layout.size());
  for (int i = 0; i < layout.size(); ++i) {
    if (!zj[i].is_number()) throw InputError(fmt::format("{}: \"z\"[{}] is not a number", path, i));
    z[i] = zj[i].get<double>();
  }
  if (!z.allFinite()) throw InputError(path + ": \"z\" has non-finite entries");
  return z;
}
}  // namespace

FileInitializer::FileInitializer(const std::string& path, const traj::ZLayout& layout)
    : FixedInitializer(readZ(path, layout), "file") {}

PerturbedInitializer::PerturbedInitializer(const Initializer& base,
                                           const Perturbation& perturbation,
                                           const traj::ZLayout& layout)
    : base_(base), perturbation_(perturbation), layout_(layout) {
  if (perturbation.space == Perturbation::Space::kNormalized) {
    prior_ = dynamic_cast<const PriorInitializer*>(&base);
    TALON_DEMAND(prior_ != nullptr, "a normalized-space perturbation needs a prior as its base");
  }
}

std::string PerturbedInitializer::name() const {
  return fmt::format("perturbed({}, {})", base_.name(), perturbation_.sigma);
}

InitResult PerturbedInitializer::initialize(const scene::Condition& c, Rng* rng) const {
  TALON_DEMAND(rng != nullptr, "a perturbed initializer needs a random stream");
  return perturb(base_.initialize(c, rng), *rng);
}

InitResult PerturbedInitializer::perturb(const InitResult& base, Rng& rng) const {
  const auto t0 = std::chrono::steady_clock::now();
  InitResult r = base;
  r.method = name();
  if (!base.ok) return r;
  const double sigma = perturbation_.sigma;
  if (perturbation_.space == Perturbation::Space::kNormalized) {
    const VecX u_hat = base.u_hat.size() == layout_.size()
                           ? base.u_hat
                           : prior_->prior().normalization().normalizeZ(base.z);
    r = prior_->fromNormalized(u_hat + sigma * rng.normalVector(layout_.size()), name());
  } else {
    for (int k = 0; k < layout_.waypointEntries(); ++k)
      r.z[k] += sigma * rng.normal() * (layout_.isPlatform(k) ? 1.0 : perturbation_.arm_fraction);
    for (int i = 0; i < layout_.pieces(); ++i)
      layout_.duration(r.z, i) *= std::exp(perturbation_.duration_log_sigma * rng.normal());
    r.u_hat.resize(0);
  }
  r.init_ms = base.init_ms + msSince(t0);
  return r;
}

}  // namespace talon::planner
