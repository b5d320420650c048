#include "talon/train/offline.h"

#include <fmt/format.h>

#include "talon/planner/batch.h"

namespace talon::learn {

TrajectoryDataset generateOfflineDataset(const planner::Pipeline& pipeline, int conditions,
                                                std::uint64_t seed, int threads,
                                                OfflineDatasetStats* stats,
                                                const std::function<void(int, int)>& progress) {
  const std::unique_ptr<planner::Initializer> heuristic = pipeline.heuristic();
  const std::vector<planner::PlanResult> plans = planner::planConditions(
      pipeline, *heuristic, seed, conditions, threads, {false}, progress);
  TrajectoryDataset d = TrajectoryDataset::empty(pipeline.layout().size());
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
                  {"project_version", TALON_VERSION}};
  if (stats != nullptr) *stats = s;
  return d;
}

}  // namespace talon::learn
