#include "talon/experiments/critic_labels.h"

#include <fmt/format.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <mutex>

#include "talon/core/checksum.h"
#include "talon/core/error.h"
#include "talon/core/parallel.h"
#include "talon/core/rng.h"
#include "talon/critic/features.h"
#include "talon/init/heuristic.h"
#include "talon/learn/hdf5_file.h"
#include "talon/planner/trajectory_file.h"
#include "talon/robot/robot_params.h"

namespace talon::experiments {

namespace {
constexpr const char* kTag = "talon-labels";  // the file kind in the HDF5 seal
constexpr int kNotFlown = -1;                 // failure code of a candidate never flown
constexpr int kSources = 5;
constexpr int kFailures = 9;  // sim::Failure values 0 .. 8

// Every column with its width (0: |z| or the feature count, checked against each other).
struct ColumnSpec {
  const char* name;
  MatX LabelDataset::*member;
  int width;  // > 0 fixed; 0 = |z|; -1 = features
};
const std::vector<ColumnSpec>& columns() {
  static const std::vector<ColumnSpec> kColumns = {{"scene", &LabelDataset::scene, 1},
                                                   {"source", &LabelDataset::source, 1},
                                                   {"variant", &LabelDataset::variant, 1},
                                                   {"c", &LabelDataset::c, 6},
                                                   {"z0", &LabelDataset::z0, 0},
                                                   {"z_star", &LabelDataset::z_star, 0},
                                                   {"features", &LabelDataset::features, -1},
                                                   {"J", &LabelDataset::objective, 1},
                                                   {"iterations", &LabelDataset::iterations, 1},
                                                   {"planned", &LabelDataset::planned, 1},
                                                   {"passed", &LabelDataset::passed, 1},
                                                   {"usable", &LabelDataset::usable, 1},
                                                   {"labels", &LabelDataset::labels, 3},
                                                   {"failure", &LabelDataset::failure, 1},
                                                   {"draw", &LabelDataset::draw, 6},
                                                   {"sim_seed", &LabelDataset::sim_seed, 2}};
  return kColumns;
}

void appendRows(MatX* to, const MatX& from) {
  const Eigen::Index r = to->rows();
  to->conservativeResize(r + from.rows(), from.cols());
  to->bottomRows(from.rows()) = from;
}

std::string chunkPath(const std::string& parts, int chunk) {
  return fmt::format("{}/chunk-{:06d}.h5", parts, chunk);
}

// Everything the rows of a chunk depend on, apart from its scene range.
std::string fingerprint(const planner::Pipeline& pipeline, const sim::Simulator& simulator,
                        const LabelJob& job, const learn::TrajectoryPrior& offline,
                        const learn::TrajectoryPrior& online) {
  Checksum sum;
  sum.add("talon-labels-1");
  sum.add(static_cast<double>(job.seed));
  critic::CriticSettings s = job.settings;
  sum.add(critic::FeatureSettings::schema().yaml(s.features, ""));
  sum.add(critic::DeploySettings::schema().yaml(s.deploy, ""));
  sum.add(critic::LabelSettings::schema().yaml(s.labels, ""));
  sum.add(opt::OptimizerSettings::schema().yaml(pipeline.optimizer(), ""));
  sum.add(robot::RobotParams::schema().yaml(pipeline.robot(), ""));
  sum.add(init::HeuristicSettings::schema().yaml(pipeline.heuristicSettings(), ""));
  sum.add(sim::SimSettings::schema().yaml(simulator.settings(), ""));
  for (const learn::TrajectoryPrior* p : {&offline, &online}) {
    const auto it = p->metadata().find("checksum");
    sum.add(it != p->metadata().end() ? it->second : std::string("none"));
  }
  return sum.hex();
}

// One scene's candidates, optimized, featurized and flown.
class SceneLabeller {
 public:
  SceneLabeller(const planner::Pipeline& pipeline, const sim::Simulator& simulator,
                const LabelJob& job, const learn::TrajectoryPrior& offline,
                const learn::TrajectoryPrior& online)
      : pipeline_(pipeline),
        simulator_(simulator),
        job_(job),
        heuristic_(pipeline.heuristic()),
        offline_(offline, pipeline.layout(), "offline"),
        deploy_(online, job.settings.deploy, pipeline.layout()),
        features_(job.settings.features, pipeline.layout(), pipeline.robot(), pipeline.scene()) {}

  LabelDataset label(int scene, opt::Workspace& workspace) const {
    const scene::Condition c = pipeline_.sampleCondition(job_.seed, scene);
    const std::uint64_t sim_seed = (job_.seed << 32) | static_cast<std::uint64_t>(scene);
    struct Candidate {
      CandidateSource source;
      int variant;
      planner::InitResult init;
    };
    std::vector<Candidate> pool;
    pool.push_back({CandidateSource::kHeuristic, 0, heuristic_->initialize(c)});
    pool.push_back({CandidateSource::kOffline, 0, offline_.initialize(c)});
    for (int call = 0; call < deploy_.calls(); ++call)
      pool.push_back({call == 0 ? CandidateSource::kOnline : CandidateSource::kDeployPerturbation,
                      call, deploy_.initialization(c, call)});
    const planner::InitResult& nominal = pool[2].init;
    Rng rng = Rng::forStream(job_.seed ^ 0x6c6162656c73ull, static_cast<std::uint64_t>(scene));
    const auto& scales = job_.settings.labels.gaussian_scales;
    for (std::size_t k = 0; k < scales.size(); ++k)
      for (int j = 0; j < job_.settings.labels.per_scale; ++j) {
        planner::InitResult r = nominal;
        r.method = fmt::format("online+gaussian{}", scales[k]);
        r.u_hat =
            nominal.u_hat + scales[k] * rng.normalVector(static_cast<int>(nominal.u_hat.size()));
        r.z = deploy_.prior().normalization().denormalizeZ(r.u_hat);
        r.ok = r.z.allFinite();
        pool.push_back({CandidateSource::kGaussian, static_cast<int>(k), r});
      }

    const int n = static_cast<int>(pool.size());
    const int zs = pipeline_.layout().size();
    LabelDataset d = LabelDataset::empty(zs, features_.size());
    for (const ColumnSpec& col : columns()) {
      const int w = col.width > 0 ? col.width : (col.width == 0 ? zs : features_.size());
      (d.*(col.member)).setZero(n, w);
    }
    const sim::SceneSample draw = sim::SceneSample::draw(simulator_.settings(), sim_seed);
    traj::MincoS3 minco;
    for (int i = 0; i < n; ++i) {
      const Candidate& cand = pool[i];
      d.scene(i) = scene;
      d.source(i) = static_cast<int>(cand.source);
      d.variant(i) = cand.variant;
      d.c.row(i) = c.vector().transpose();
      if (cand.init.ok && cand.init.z.size() == zs && cand.init.z.allFinite())
        d.z0.row(i) = cand.init.z.transpose();
      d.draw.row(i) << draw.object_mass_kg, draw.friction, draw.offset_m.x(), draw.offset_m.y(),
          draw.yaw_rad, draw.width_m;
      d.sim_seed.row(i) << static_cast<double>(sim_seed >> 32),
          static_cast<double>(sim_seed & 0xffffffffull);
      d.failure(i) = kNotFlown;
      planner::PlanResult plan;
      try {
        plan = pipeline_.planFrom(c, cand.init, workspace, {true});
      } catch (const InputError&) {
        continue;  // a perturbed guess the optimizer refuses: not planned
      }
      if (!plan.planned()) continue;
      const VecX& z = plan.optimization.z;
      d.planned(i) = 1;
      d.z_star.row(i) = z.transpose();
      d.objective(i) = plan.optimization.objective;
      d.iterations(i) = plan.optimization.iterations;
      d.passed(i) = plan.passed();
      d.usable(i) = plan.usable();
      pipeline_.model().buildTrajectory(c, z, &minco);
      d.features.row(i) = features_.compute(c, z, &minco).transpose();
      try {
        const sim::Outcome o = simulator_.run(
            pipeline_.model().sampleTrajectory(c, z, simulator_.settings().reference_rate_hz),
            sim_seed, sim::RunOptions{true});
        d.labels.row(i) << o.contact, o.lift, o.complete;
        d.failure(i) = static_cast<int>(o.failure);
      } catch (const InputError&) {
        // the simulator refuses the reference (too long, far away): not flown, all labels 0
      }
    }
    // A solve that ended on a non-finite J (a guess outside every constraint) is stored as
    // 1e300: the file holds finite numbers only, and such a row never passes tau_J.
    if (!d.objective.allFinite())
      d.objective = d.objective.unaryExpr([](double v) { return std::isfinite(v) ? v : 1e300; });
    return d;
  }

 private:
  const planner::Pipeline& pipeline_;
  const sim::Simulator& simulator_;
  const LabelJob& job_;
  std::unique_ptr<planner::Initializer> heuristic_;
  planner::PriorInitializer offline_;
  deploy::DeployInitializer deploy_;
  critic::FeatureMap features_;
};

void checkJob(const LabelJob& job) {
  job.settings.validate();
  if (job.scenes < 1) throw InputError("label collection: --scenes must be >= 1");
  if (job.seed >= (1ull << 31))
    throw InputError("label collection: --seed must be < 2^31 (it forms the simulator seeds)");
  if (job.parts.empty()) throw InputError("label collection: no parts folder");
}
}  // namespace

const char* candidateSourceName(CandidateSource s) {
  switch (s) {
    case CandidateSource::kHeuristic:
      return "heuristic";
    case CandidateSource::kOffline:
      return "offline";
    case CandidateSource::kOnline:
      return "online";
    case CandidateSource::kDeployPerturbation:
      return "deploy_perturbation";
    case CandidateSource::kGaussian:
      return "gaussian";
  }
  return "?";
}

LabelDataset LabelDataset::empty(int z_size, int feature_size) {
  LabelDataset d;
  for (const ColumnSpec& col : columns()) {
    const int w = col.width > 0 ? col.width : (col.width == 0 ? z_size : feature_size);
    (d.*(col.member)).resize(0, w);
  }
  return d;
}

void LabelDataset::append(const LabelDataset& other) {
  for (const ColumnSpec& col : columns()) {
    TALON_DEMAND((this->*(col.member)).cols() == (other.*(col.member)).cols(),
                 "LabelDataset::append: column widths differ");
    appendRows(&(this->*(col.member)), other.*(col.member));
  }
}

std::string LabelDataset::checksum() const {
  Checksum sum;
  for (const ColumnSpec& col : columns()) {
    const MatX& m = this->*(col.member);
    sum.add(col.name);
    sum.add(static_cast<double>(m.rows()));
    sum.add(static_cast<double>(m.cols()));
    sum.addRowMajor(m);
  }
  for (const auto& [k, v] : attributes)
    if (k != "checksum" && k != "data_hash") {
      sum.add(k);
      sum.add(v);
    }
  return sum.hex();
}

std::string LabelDataset::hash() const {
  Checksum sum;
  for (const MatX* m : {&c, &z_star, &labels, &scene})
    sum.addRowMajor(*m);
  return sum.hex();
}

VecX LabelDataset::deployCalls() const {
  VecX call(size());
  for (int i = 0; i < size(); ++i) {
    const auto s = static_cast<CandidateSource>(std::lround(source(i)));
    call[i] = s == CandidateSource::kOnline               ? 0.0
              : s == CandidateSource::kDeployPerturbation ? variant(i)
                                                          : -1.0;
  }
  return call;
}

void LabelDataset::save(const std::string& path) const {
  std::map<std::string, const MatX*> arrays;
  for (const ColumnSpec& col : columns()) {
    TALON_DEMAND((this->*(col.member)).rows() == size(), "LabelDataset: columns differ in length");
    arrays[col.name] = &(this->*(col.member));
  }
  std::map<std::string, std::string> attrs;
  for (const auto& [k, v] : attributes)
    if (k != "data_hash" && k != "checksum") attrs[k] = v;
  attrs["data_hash"] = hash();
  attrs["checksum"] = checksum();
  learn::hdf5::write(path, kTag, arrays, attrs);
}

LabelDataset LabelDataset::load(const std::string& path) {
  const learn::hdf5::Reader file(path, kTag, "collect it again with talon dataset critic");
  LabelDataset d;
  for (const ColumnSpec& col : columns())
    d.*(col.member) = file.matrix(col.name, col.width > 0 ? col.width : 0);
  d.attributes = file.attributes();
  const Eigen::Index n = d.scene.rows();
  for (const ColumnSpec& col : columns())
    if ((d.*(col.member)).rows() != n) throw InputError(path + ": columns differ in length");
  if (d.z0.cols() != d.z_star.cols())
    throw InputError(path + ": 'z0' and 'z_star' differ in width");
  const auto stored = d.attributes.find("checksum");
  if (stored == d.attributes.end()) throw InputError(path + ": no checksum attribute");
  if (stored->second != d.checksum())
    throw InputError(
        fmt::format("{}: checksum mismatch (stored {}, content {}): the file is corrupt", path,
                    stored->second, d.checksum()));
  for (const ColumnSpec& col : columns())
    if (!(d.*(col.member)).allFinite())
      throw InputError(fmt::format("{}: '{}' has non-finite values", path, col.name));
  auto flag = [](double v) { return v == 0.0 || v == 1.0; };
  for (Eigen::Index r = 0; r < n; ++r) {
    const bool ok = flag(d.planned(r)) && flag(d.passed(r)) && flag(d.usable(r)) &&
                    flag(d.labels(r, 0)) && flag(d.labels(r, 1)) && flag(d.labels(r, 2)) &&
                    d.source(r) >= 0 && d.source(r) < kSources && d.failure(r) >= kNotFlown &&
                    d.failure(r) < kFailures && d.scene(r) >= 0 &&
                    d.scene(r) == std::floor(d.scene(r));
    if (!ok) throw InputError(fmt::format("{}: row {} has values outside their ranges", path, r));
  }
  return d;
}

LabelScale labelScale(const std::string& name) {
  // small: 3,000 scenes x 8 candidates = 24,000 labels (about 20 min on 2 cores);
  // paper: 28,454 scenes x 8 = 227,632 labels, the paper's 227,626 rounded up to whole scenes.
  if (name == "small") return {"small", 3000};
  if (name == "paper") return {"paper", 28454};
  throw InputError("--scale must be small or paper, not '" + name + "'");
}

int candidatesPerScene(const critic::CriticSettings& s) {
  return 2 + s.deploy.max_calls +
         static_cast<int>(s.labels.gaussian_scales.size()) * s.labels.per_scale;
}

int collectLabels(const planner::Pipeline& pipeline, const sim::Simulator& simulator,
                  const LabelJob& job, const std::function<void(int, int)>& progress) {
  checkJob(job);
  const learn::TrajectoryPrior offline = learn::TrajectoryPrior::load(job.offline_prior);
  const learn::TrajectoryPrior online = learn::TrajectoryPrior::load(job.online_prior);
  const std::string fp = fingerprint(pipeline, simulator, job, offline, online);
  std::error_code ec;
  std::filesystem::create_directories(job.parts, ec);
  if (ec || !std::filesystem::is_directory(job.parts))
    throw InputError(fmt::format("parts folder {}: cannot be created or is not a folder ({})",
                                 job.parts, ec ? ec.message() : "a file of that name exists"));
  const int per_chunk = job.settings.labels.scenes_per_chunk;
  const int chunks = (job.scenes + per_chunk - 1) / per_chunk;
  const SceneLabeller labeller(pipeline, simulator, job, offline, online);
  std::vector<int> mine;
  int my_scenes = 0;
  for (int k = job.rank; k < chunks; k += job.ranks) {
    mine.push_back(k);
    my_scenes += std::min(per_chunk, job.scenes - k * per_chunk);
  }
  int done = 0, computed = 0;
  for (const int k : mine) {
    const int first = k * per_chunk;
    const int count = std::min(per_chunk, job.scenes - first);
    const std::string path = chunkPath(job.parts, k);
    if (std::filesystem::exists(path)) {
      try {
        const LabelDataset old = LabelDataset::load(path);
        const auto& a = old.attributes;
        if (a.count("fingerprint") == 0 || a.at("fingerprint") != fp)
          throw InputError(fmt::format(
              "{}: made from other inputs (models, settings or seed) than this run; use "
              "another --parts folder or --restart",
              path));
        if (a.count("first_scene") > 0 && a.at("first_scene") == std::to_string(first) &&
            a.count("scenes") > 0 && a.at("scenes") == std::to_string(count)) {
          done += count;
          if (progress) progress(done, my_scenes);
          continue;  // finished earlier
        }
      } catch (const InputError& e) {
        if (std::string(e.what()).find("made from other inputs") != std::string::npos) throw;
        std::cerr << "warning: " << e.what() << "; collecting the chunk again\n";
      }
    }
    std::vector<LabelDataset> rows(count);
    std::atomic<int> scene_done{0};
    std::mutex m;
    parallelFor(
        count, job.threads, [&] { return pipeline.makeWorkspace(); },
        [&](opt::Workspace& ws, int i) {
          rows[i] = labeller.label(first + i, ws);
          const int d = ++scene_done;
          if (progress) {
            std::lock_guard<std::mutex> lock(m);
            progress(done + d, my_scenes);
          }
        });
    LabelDataset chunk = LabelDataset::empty(
        pipeline.layout().size(), critic::FeatureLayout{pipeline.layout().size()}.size());
    for (const LabelDataset& r : rows)
      chunk.append(r);
    chunk.attributes = {{"fingerprint", fp},
                        {"chunk", std::to_string(k)},
                        {"first_scene", std::to_string(first)},
                        {"scenes", std::to_string(count)},
                        {"seed", std::to_string(job.seed)}};
    chunk.save(path);
    done += count;
    ++computed;
  }
  return computed;
}

LabelDataset mergeLabels(const planner::Pipeline& pipeline, const sim::Simulator& simulator,
                         const LabelJob& job) {
  checkJob(job);
  const learn::TrajectoryPrior offline = learn::TrajectoryPrior::load(job.offline_prior);
  const learn::TrajectoryPrior online = learn::TrajectoryPrior::load(job.online_prior);
  const std::string fp = fingerprint(pipeline, simulator, job, offline, online);
  const int per_chunk = job.settings.labels.scenes_per_chunk;
  const int chunks = (job.scenes + per_chunk - 1) / per_chunk;
  const int zs = pipeline.layout().size();
  const critic::FeatureLayout f{zs};
  LabelDataset all = LabelDataset::empty(zs, f.size());
  for (int k = 0; k < chunks; ++k) {
    const std::string path = chunkPath(job.parts, k);
    if (!std::filesystem::exists(path))
      throw InputError(path + ": missing (a rank has not finished; run the collection again)");
    const LabelDataset part = LabelDataset::load(path);
    const int first = k * per_chunk, count = std::min(per_chunk, job.scenes - first);
    const auto& a = part.attributes;
    if (a.count("fingerprint") == 0 || a.at("fingerprint") != fp)
      throw InputError(path + ": made from other inputs than this run");
    if (a.count("first_scene") == 0 || a.at("first_scene") != std::to_string(first) ||
        a.count("scenes") == 0 || a.at("scenes") != std::to_string(count))
      throw InputError(path + ": holds another scene range than this run's chunk");
    all.append(part);
  }
  std::string sources, failures, names;
  for (int s = 0; s < kSources; ++s)
    sources += fmt::format("{}{}={}", s ? "," : "", s,
                           candidateSourceName(static_cast<CandidateSource>(s)));
  failures = fmt::format("{}=not_flown", kNotFlown);
  for (int k = 0; k < kFailures; ++k)
    failures += fmt::format(",{}={}", k, sim::failureName(static_cast<sim::Failure>(k)));
  for (int k = 0; k < f.size(); ++k)
    names += (k ? "," : "") + critic::featureName(f, k);
  all.attributes = {{"fingerprint", fp},
                    {"seed", std::to_string(job.seed)},
                    {"scenes", std::to_string(job.scenes)},
                    {"candidates_per_scene", std::to_string(candidatesPerScene(job.settings))},
                    {"source_names", sources},
                    {"failure_names", failures},
                    {"label_names", "contact,lift,complete"},
                    {"draw_names", "object_mass_kg,friction,offset_x_m,offset_y_m,yaw_rad,width_m"},
                    {"sim_seed", "(seed << 32) | scene, stored as [high 32 bits, low 32 bits]"},
                    {"feature_names", names},
                    {"pre_offset_s", fmt::format("{:.17g}", job.settings.features.pre_offset_s)},
                    {"post_offset_s", fmt::format("{:.17g}", job.settings.features.post_offset_s)},
                    {"offline_prior", job.offline_prior},
                    {"online_prior", job.online_prior},
                    {"project_version", TALON_VERSION}};
  return all;
}

}  // namespace talon::experiments
