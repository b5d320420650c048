// `talon dataset critic`: label collection for the Execution-Aware Critic (more critic
// commands are registered here as they arrive).
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "mpi_partition.h"
#include "talon/core/error.h"
#include "talon/core/parallel.h"
#include "talon/critic/settings.h"
#include "talon/experiments/critic_labels.h"
#include "talon/sim/settings.h"

namespace talon::cli {

namespace {

std::string modelPath(const std::string& name) {
  return std::string(TALON_SOURCE_DIR) + "/models/" + name;
}

// ---------------------------------------------------------------- dataset critic
struct LabelOptions {
  planner::PlannerFiles files;
  std::string sim_file = sim::defaultSimPath();
  std::string critic_file = critic::defaultCriticPath();
  std::string offline = modelPath("prior-offline.safetensors");
  std::string online = modelPath("prior-online.safetensors");
  std::string scale;
  int scenes = 0;
  std::uint64_t seed = 300;
  std::string out, parts;
  int jobs = 0;
  bool restart = false, merge_only = false;
};

void runLabels(const LabelOptions& o) {
  if (!o.scale.empty() && o.scenes > 0)
    throw InputError("give --scale or --scenes, not both");
  checkOutputs({o.out});
  experiments::LabelJob job;
  job.scenes = o.scenes > 0 ? o.scenes : experiments::labelScale(o.scale.empty() ? "small" : o.scale).scenes;
  job.seed = o.seed;
  job.offline_prior = o.offline;
  job.online_prior = o.online;
  job.settings = critic::loadCriticSettings(o.critic_file);
  job.parts = o.parts.empty() ? o.out + ".parts" : o.parts;
  job.threads = threadCount(o.jobs);
  const learn::Partition partition = processPartition();
  job.rank = partition.rank;
  job.ranks = partition.size;
  const bool lead = partition.rank == 0;
  const planner::Pipeline pipeline = planner::Pipeline::load(o.files);
  const sim::Simulator simulator(pipeline.robot(), pipeline.scene(),
                                 sim::loadSimSettings(o.sim_file));
  if (o.restart && lead && std::filesystem::exists(job.parts))
    for (const auto& entry : std::filesystem::directory_iterator(job.parts))
      if (entry.path().filename().string().rfind("chunk-", 0) == 0)
        std::filesystem::remove(entry.path());
  if (partition.size > 1) {  // nobody starts before rank 0 has cleared the folder
    std::vector<double> barrier{0.0};
    partition.share(&barrier);
  }
  if (!o.merge_only) {
    const int per_scene = experiments::candidatesPerScene(job.settings);
    Progress progress(fmt::format("labels ({} candidates per scene, rank {} of {}): scenes",
                                  per_scene, partition.rank, partition.size));
    const int computed = experiments::collectLabels(
        pipeline, simulator, job, [&](int done, int total) { progress(done, total); });
    if (lead || partition.size > 1)
      std::cerr << fmt::format("rank {}: {} chunk(s) collected now, the others were finished\n",
                               partition.rank, computed);
    if (partition.size > 1) {  // the merge waits for every rank's chunks
      std::vector<double> barrier{0.0};
      partition.share(&barrier);
    }
  }
  if (!lead) return;
  experiments::LabelDataset d = experiments::mergeLabels(pipeline, simulator, job);
  d.attributes["command"] =
      fmt::format("talon dataset critic --scenes {} --seed {} --out {}", job.scenes, job.seed, o.out);
  d.save(o.out);
  int flown = 0, complete = 0, passed = 0;
  for (int i = 0; i < d.size(); ++i) {
    flown += d.failure(i) >= 0;
    complete += d.labels(i, 2) > 0.5;
    passed += d.passed(i) > 0.5;
  }
  std::cout << fmt::format(
      "{} scenes, {} candidates: {} passed, {} flown, {} complete ({:.1f} % of flown); data hash "
      "{} -> {}\n",
      job.scenes, d.size(), passed, flown, complete, flown > 0 ? 100.0 * complete / flown : 0.0,
      d.hash(), o.out);
}

}  // namespace

void registerCriticCommands(CLI::App& app) {
  CLI::App* dataset = app.get_subcommand("dataset");
  auto l = std::make_shared<LabelOptions>();
  CLI::App* labels = dataset->add_subcommand(
      "critic",
      "Critic labels: per scene the heuristic, Offline, Online, deploy-perturbed and Gaussian "
      "candidates, optimized, featurized and flown (HDF5; resumable, MPI-sharded)");
  addPlannerOptions(labels, &l->files);
  labels->add_option("--sim", l->sim_file, "Simulator settings (YAML)");
  labels->add_option("--critic-config", l->critic_file, "Critic settings (YAML)");
  labels->add_option("--offline", l->offline, "Offline prior");
  labels->add_option("--online", l->online, "Online prior");
  labels->add_option("--scale", l->scale, "small (3,000 scenes, < 1 h here) or paper (28,454)");
  labels->add_option("--scenes", l->scenes, "Number of scenes (instead of --scale)");
  labels->add_option("--seed", l->seed, "Condition seed (disjoint from the evaluation's 900)");
  labels->add_option("--out", l->out, "Output HDF5 file")->required();
  labels->add_option("--parts", l->parts,
                     "Folder of the finished chunks (default: OUT.parts); a run resumes from it");
  labels->add_option("--jobs", l->jobs, "Threads per process (default: all cores)");
  labels->add_flag("--restart", l->restart, "Discard finished chunks and start over");
  labels->add_flag("--merge-only", l->merge_only,
                   "Only join the finished chunks (after ranks ran as separate jobs)");
  labels->callback([l] { runLabels(*l); });
}

}  // namespace talon::cli
