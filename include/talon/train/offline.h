/// @file
/// The offline dataset of the trajectory prior (`subsec:offline_supervised_learning`): sampled
/// conditions planned by the pipeline from the heuristic; the trajectories that pass tau_J are
/// kept as (c, z0, u*) rows.
#pragma once

#include <functional>
#include <map>
#include <string>

#include "talon/learn/dataset.h"
#include "talon/planner/pipeline.h"
#include "talon/train/trainer.h"

namespace talon::train {

/// What generateOfflineDataset() did.
struct OfflineDatasetStats {
  int conditions = 0;     ///< conditions planned
  int kept = 0;           ///< rows kept (J <= tau_J)
  int init_failures = 0;  ///< conditions the heuristic could not initialize
};

/// Plans conditions 0 .. n-1 of @p seed from the heuristic on @p threads threads and keeps the
/// passing ones, in condition order (the result does not depend on the thread count).
/// @p progress (may be empty) gets (done, total). Attributes record seed, count and tau_J.
learn::TrajectoryDataset generateOfflineDataset(const planner::Pipeline& pipeline, int conditions,
                                                std::uint64_t seed, int threads,
                                                OfflineDatasetStats* stats = nullptr,
                                                const std::function<void(int, int)>& progress = {});

/// The metadata of a prior trained offline on @p data (read from @p data_path): kind, data
/// hash, file, seed, epochs, best epoch and validation MSE.
std::map<std::string, std::string> offlineMetadata(const learn::TrajectoryDataset& data,
                                                   const std::string& data_path,
                                                   const PriorTrainSettings& settings,
                                                   const PriorTrainReport& report);

}  // namespace talon::train
