#include "talon/experiments/critic_labels.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <optional>

#include "talon/core/checksum.h"
#include "talon/core/error.h"
#include "talon/core/parallel.h"
#include "talon/core/rng.h"
#include "talon/critic/features.h"
#include "talon/experiments/execution.h"
#include "talon/init/heuristic.h"
#include "talon/learn/hdf5_file.h"
#include "talon/planner/trajectory_file.h"
#include "talon/robot/robot_params.h"

namespace talon::experiments {

using critic::CandidateSource;
using critic::LabelDataset;

namespace {
std::string chunkPath(const std::string& parts, int chunk) {
  return fmt::format("{}/chunk-{:06d}.h5", parts, chunk);
}

// A name chunkPath makes: "chunk-" six digits ".h5".
bool isChunkName(const std::string& name) {
  if (name.size() != 15 || name.rfind("chunk-", 0) != 0 || name.substr(12) != ".h5") return false;
  return std::all_of(name.begin() + 6, name.begin() + 12,
                     [](char ch) { return ch >= '0' && ch <= '9'; });
}

// Everything the rows of a chunk depend on, apart from its scene range.
std::string fingerprint(const deploy::Session& session, const LabelJob& job,
                        const learn::TrajectoryPrior& offline) {
  const planner::Pipeline& pipeline = session.pipeline();
  const critic::CriticSettings& s = session.criticSettings();
  Checksum sum;
  sum.add("talon-labels-1");
  sum.add(static_cast<double>(job.seed));
  sum.add(critic::FeatureSettings::schema().yaml(s.features, ""));
  sum.add(deploy::DeploySettings::schema().yaml(session.deploySettings(), ""));
  sum.add(critic::LabelSettings::schema().yaml(s.labels, ""));
  sum.add(opt::OptimizerSettings::schema().yaml(pipeline.optimizer(), ""));
  sum.add(robot::RobotParams::schema().yaml(pipeline.robot(), ""));
  sum.add(init::HeuristicSettings::schema().yaml(pipeline.heuristicSettings(), ""));
  sum.add(sim::SimSettings::schema().yaml(session.simSettings(), ""));
  for (const learn::TrajectoryPrior* p : {&offline, &session.prior().prior()}) {
    const auto it = p->metadata().find("checksum");
    sum.add(it != p->metadata().end() ? it->second : std::string("none"));
  }
  return sum.hex();
}

// One scene's candidates, optimized, featurized and flown.
class SceneLabeller {
 public:
  SceneLabeller(const deploy::Session& session, const LabelJob& job,
                const learn::TrajectoryPrior& offline)
      : session_(session),
        pipeline_(session.pipeline()),
        job_(job),
        heuristic_(pipeline_.heuristic()),
        offline_(offline, pipeline_.layout(), pipeline_.scene().conditionSize(), "offline"),
        deploy_(deploy::deployCandidates(session.prior(), session.deploySettings())),
        features_(session.criticSettings().features, pipeline_.layout(), pipeline_.robot(),
                  pipeline_.scene()) {
    const critic::LabelSettings& labels = session.criticSettings().labels;
    for (const double scale : labels.gaussian_scales) {
      planner::Perturbation p;
      p.space = planner::Perturbation::Space::kNormalized;
      p.sigma = scale;
      gaussian_.emplace_back(deploy_.front(), p, pipeline_.layout());
    }
  }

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
    for (std::size_t call = 0; call < deploy_.size(); ++call)
      pool.push_back({call == 0 ? CandidateSource::kOnline : CandidateSource::kDeployPerturbation,
                      static_cast<int>(call), deploy_[call].initialize(c)});
    const planner::InitResult nominal = pool[2].init;
    Rng rng = Rng::forStream(job_.seed ^ 0x6c6162656c73ull, static_cast<std::uint64_t>(scene));
    for (std::size_t k = 0; k < gaussian_.size(); ++k)
      for (int j = 0; j < session_.criticSettings().labels.per_scale; ++j)
        pool.push_back(
            {CandidateSource::kGaussian, static_cast<int>(k), gaussian_[k].perturb(nominal, rng)});

    const int n = static_cast<int>(pool.size());
    const int zs = pipeline_.layout().size();
    LabelDataset d =
        LabelDataset::zeros(n, zs, features_.size(), pipeline_.scene().conditionSize());
    const sim::SceneSample draw = sim::SceneSample::draw(session_.simSettings(), sim_seed);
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
      d.failure(i) = critic::kNotFlownCode;
      const planner::PlanResult plan = pipeline_.planFrom(c, cand.init, workspace, {true});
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
      const sim::Outcome o = session_.fly(c, z, sim_seed, deploy::kDecided);
      if (o.failure == sim::Failure::kNotFlown) continue;  // all labels 0, not flown
      for (int e = 0; e < scene::kTaskEvents; ++e)
        d.labels(i, e) = o.events[e];
      d.failure(i) = static_cast<int>(o.failure);
    }
    // A solve that ended on a non-finite J (a guess outside every constraint) is stored as
    // 1e300: the file holds finite numbers only, and such a row never passes tau_J.
    if (!d.objective.allFinite())
      d.objective = d.objective.unaryExpr([](double v) { return std::isfinite(v) ? v : 1e300; });
    return d;
  }

 private:
  const deploy::Session& session_;
  const planner::Pipeline& pipeline_;
  const LabelJob& job_;
  std::unique_ptr<planner::Initializer> heuristic_;
  planner::PriorInitializer offline_;
  std::vector<planner::PriorInitializer> deploy_;
  std::vector<planner::PerturbedInitializer> gaussian_;
  critic::FeatureMap features_;
};

void checkJob(const LabelJob& job) {
  if (job.scenes < 1) throw InputError("label collection: --scenes must be >= 1");
  if (job.seed >= (1ull << 31))
    throw InputError("label collection: --seed must be < 2^31 (it forms the simulator seeds)");
  if (job.parts.empty()) throw InputError("label collection: no parts folder");
}
}  // namespace

namespace {
// The failure codes of a label file, "-1=not_flown,0=none,...": every sim::Failure a flown
// candidate can have (the label file's own list bounds its codes).
std::string failureNames() {
  constexpr int kFlownFailures = static_cast<int>(sim::Failure::kNotFlown);  // kNone .. before
  std::string failures = fmt::format("{}=not_flown", critic::kNotFlownCode);
  for (int k = 0; k < kFlownFailures; ++k)
    failures += fmt::format(",{}={}", k, sim::failureName(static_cast<sim::Failure>(k)));
  return failures;
}
}  // namespace

int labelScenes(Scale scale) {
  // small: 3,000 scenes x 8 candidates = 24,000 labels (about 20 min on 2 cores);
  // paper: 28,454 scenes x 8 = 227,632 labels, the paper's 227,626 rounded up to whole scenes.
  return scale == Scale::kPaper ? 28454 : 3000;
}

int candidatesPerScene(const deploy::Session& session) {
  const critic::LabelSettings& s = session.criticSettings().labels;
  return 2 + session.deploySettings().max_calls +
         static_cast<int>(s.gaussian_scales.size()) * s.per_scale;
}

int collectLabels(const deploy::Session& session, const LabelJob& job,
                  const std::function<void(int, int)>& progress) {
  checkJob(job);
  const planner::Pipeline& pipeline = session.pipeline();
  const learn::TrajectoryPrior offline = learn::TrajectoryPrior::load(job.offline_prior);
  const std::string fp = fingerprint(session, job, offline);
  std::error_code ec;
  std::filesystem::create_directories(job.parts, ec);
  if (ec || !std::filesystem::is_directory(job.parts))
    throw InputError(fmt::format("parts folder {}: cannot be created or is not a folder ({})",
                                 job.parts, ec ? ec.message() : "a file of that name exists"));
  const int per_chunk = session.criticSettings().labels.scenes_per_chunk;
  const int chunks = (job.scenes + per_chunk - 1) / per_chunk;
  const SceneLabeller labeller(session, job, offline);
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
    std::optional<LabelDataset> old;
    if (std::filesystem::exists(path)) {
      try {
        old = LabelDataset::load(path);
      } catch (const InputError& e) {  // a damaged or foreign file: this run rewrites it
        std::cerr << "warning: " << e.what() << "; collecting the chunk again\n";
      }
    }
    if (old) {
      const auto& a = old->attributes;
      if (a.count("fingerprint") == 0 || a.at("fingerprint") != fp)
        throw InputError(
            fmt::format("{}: made from other inputs (models, settings or seed) than this run; use "
                        "another --parts folder or --restart",
                        path));
      if (a.count("first_scene") > 0 && a.at("first_scene") == std::to_string(first) &&
          a.count("scenes") > 0 && a.at("scenes") == std::to_string(count)) {
        done += count;
        if (progress) progress(done, my_scenes);
        continue;  // finished earlier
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
    const int nc = pipeline.scene().conditionSize();
    LabelDataset chunk = LabelDataset::empty(
        pipeline.layout().size(), critic::FeatureLayout{pipeline.layout().size(), nc}.size(), nc);
    for (const LabelDataset& r : rows)
      chunk.append(r);
    chunk.attributes = {{"fingerprint", fp},
                        {"failure_names", failureNames()},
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

LabelDataset mergeLabels(const deploy::Session& session, const LabelJob& job) {
  checkJob(job);
  const planner::Pipeline& pipeline = session.pipeline();
  const critic::CriticSettings& settings = session.criticSettings();
  const learn::TrajectoryPrior offline = learn::TrajectoryPrior::load(job.offline_prior);
  const std::string fp = fingerprint(session, job, offline);
  const int per_chunk = settings.labels.scenes_per_chunk;
  const int chunks = (job.scenes + per_chunk - 1) / per_chunk;
  const int zs = pipeline.layout().size();
  const critic::FeatureLayout f{zs, pipeline.scene().conditionSize()};
  LabelDataset all = LabelDataset::empty(zs, f.size(), f.condition_size);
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
  std::string sources, names;
  for (int s = 0; s < critic::kCandidateSources; ++s)
    sources += fmt::format("{}{}={}", s ? "," : "", s,
                           critic::candidateSourceName(static_cast<CandidateSource>(s)));
  for (int k = 0; k < f.size(); ++k)
    names += (k ? "," : "") + critic::featureName(f, k);
  all.attributes = {
      {"fingerprint", fp},
      {"seed", std::to_string(job.seed)},
      {"scenes", std::to_string(job.scenes)},
      {"candidates_per_scene", std::to_string(candidatesPerScene(session))},
      {"source_names", sources},
      {"failure_names", failureNames()},
      {"perception", enumName(session.simSettings().perception)},
      {"label_names", critic::headNamesText(critic::headNames(pipeline.scene().task))},
      {"draw_names", "object_mass_kg,friction,offset_x_m,offset_y_m,yaw_rad,width_m"},
      {"sim_seed", "(seed << 32) | scene, stored as [high 32 bits, low 32 bits]"},
      {"feature_names", names},
      {"pre_offset_s", fmt::format("{:.17g}", settings.features.pre_offset_s)},
      {"post_offset_s", fmt::format("{:.17g}", settings.features.post_offset_s)},
      {"offline_prior", job.offline_prior},
      {"online_prior", session.files().prior},
      {"project_version", TALON_VERSION}};
  return all;
}

critic::LabelDataset runLabelCollection(
    const deploy::Session& session, LabelJob job, const learn::Partition& partition, bool restart,
    bool merge_only, const std::function<void(const std::string&)>& note,
    const std::function<void(const std::string&, int, int)>& progress) {
  job.rank = partition.rank;
  job.ranks = partition.size;
  const bool lead = partition.rank == 0;
  auto barrier = [&] {  // every rank waits here for the others (one MPI_Allreduce)
    if (partition.size <= 1) return;
    std::vector<double> nothing{0.0};
    partition.share(&nothing);
  };
  // --restart removes the chunks this command writes (chunkPath: chunk-NNNNNN.h5, regular
  // files) and nothing else a user keeps in the folder.
  if (restart && lead && std::filesystem::exists(job.parts))
    for (const auto& entry : std::filesystem::directory_iterator(job.parts))
      if (entry.is_regular_file() && isChunkName(entry.path().filename().string()))
        std::filesystem::remove(entry.path());
  barrier();  // nobody starts before rank 0 has cleared the folder
  if (!merge_only) {
    const int computed = collectLabels(session, job, [&](int done, int total) {
      if (progress)
        progress(fmt::format("rank {} of {}: scenes", job.rank, job.ranks), done, total);
    });
    if (note && (lead || partition.size > 1))
      note(fmt::format("rank {}: {} chunk(s) collected now (chunks finished earlier kept)",
                       job.rank, computed));
    barrier();  // the merge waits for every rank's chunks
  }
  if (!lead) return LabelDataset::empty(0, 0);
  return mergeLabels(session, job);
}

std::string labelSummary(const critic::LabelDataset& d) {
  int flown = 0, complete = 0, passed = 0;
  for (int i = 0; i < d.size(); ++i) {
    flown += d.failure(i) >= 0;
    complete += d.labels(i, critic::index(critic::Head::kComplete)) > 0.5;
    passed += d.passed(i) > 0.5;
  }
  const auto scenes = d.attributes.find("scenes");
  return fmt::format(
      "{} scenes, {} candidates: {} passed, {} flown, {} complete ({:.1f} % of flown); data hash "
      "{}",
      scenes != d.attributes.end() ? scenes->second : "?", d.size(), passed, flown, complete,
      flown > 0 ? 100.0 * complete / flown : 0.0, d.hash());
}

}  // namespace talon::experiments
