#include "talon/train/offline.h"

#include "talon/train/trainer.h"

#include <fmt/format.h>

#include <filesystem>

#include "talon/planner/batch.h"

namespace talon::train {

learn::TrajectoryDataset generateOfflineDataset(const planner::Pipeline& pipeline, int conditions,
                                                std::uint64_t seed, int threads,
                                                OfflineDatasetStats* stats,
                                                const std::function<void(int, int)>& progress) {
  // The full budget: the dataset is made once, offline, and the heuristic needs a median ~115
  // iterations (docs/DECISIONS.md, "tau_iter").
  const int budget = pipeline.optimizer().lbfgs.offline_max_iterations;
  const planner::Pipeline full = pipeline.withIterationLimit(budget);
  const std::unique_ptr<planner::Initializer> heuristic = full.heuristic();
  const std::vector<planner::PlanResult> plans =
      planner::planConditions(full, *heuristic, seed, conditions, threads, {false}, progress);
  learn::TrajectoryDataset d =
      learn::TrajectoryDataset::empty(pipeline.layout().size(), pipeline.scene().conditionSize());
  OfflineDatasetStats s;
  s.conditions = conditions;
  for (const planner::PlanResult& p : plans) {
    s.init_failures += !p.planned();
    if (!p.passed()) continue;
    d.append(p.condition.vector(), p.init.z, p.optimization.z, p.optimization.objective,
             p.optimization.iterations);
  }
  s.kept = d.size();
  d.attributes = {{"kind", "offline: heuristic -> optimizer, kept J <= tau_J"},
                  {"seed", std::to_string(seed)},
                  {"conditions", std::to_string(conditions)},
                  {"tau_J", fmt::format("{}", pipeline.optimizer().calibration.tau_J)},
                  {"max_iterations", std::to_string(budget)},
                  {"project_version", TALON_VERSION}};
  if (stats != nullptr) *stats = s;
  return d;
}

std::map<std::string, std::string> offlineMetadata(const learn::TrajectoryDataset& data,
                                                   const std::string& data_path,
                                                   const PriorTrainSettings& settings,
                                                   const PriorTrainReport& report) {
  return {{"kind", "offline"},
          {"data_hash", data.hash()},
          {"data_file", std::filesystem::path(data_path).filename().string()},
          {"seed", std::to_string(settings.seed)},
          {"epochs", std::to_string(report.epochs)},
          {"best_epoch", std::to_string(report.best_epoch)},
          {"validation_mse", fmt::format("{:.6g}", report.validation_loss)}};
}

}  // namespace talon::train
