/// @file
/// Label collection for the Execution-Aware Critic (`subsec:execution_aware_critic`): for each
/// scene (condition i of the seed, simulator randomization seed (seed << 32) | i) a pool of
/// candidates -- the heuristic, the Offline and Online predictions, the deployed planner's fixed
/// perturbations of the Online prediction and Gaussian perturbations of it at several scales --
/// each optimized by the deployed optimizer, featurized (Psi) and flown in the simulator.
///
/// The work is split into chunks of scenes; each chunk is one sealed HDF5 file in a parts
/// folder, written atomically and stamped with a fingerprint of every input, so a killed run
/// resumes where it stopped (finished chunks are kept, none is written twice) and MPI ranks
/// (chunk k belongs to rank k % size) fill the same folder; merge() joins the chunks in order,
/// so the dataset does not depend on the number of threads or processes.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "talon/core/types.h"
#include "talon/critic/labels.h"
#include "talon/critic/settings.h"
#include "talon/deploy/session.h"
#include "talon/experiments/scale.h"
#include "talon/learn/partition.h"

namespace talon::experiments {

/// The scenes of a label collection at @p scale (see Scale).
int labelScenes(Scale scale);

/// Inputs of a label collection (the session gives the Online prior, the candidate pool and
/// feature times of its critic settings, the deploy perturbations and the simulator).
struct LabelJob {
  int scenes = 0;             ///< scenes 0 .. scenes - 1
  std::uint64_t seed = 0;     ///< condition seed (and simulator seeds)
  std::string offline_prior;  ///< Offline model path
  std::string parts;          ///< folder of the chunk files
  int threads = 1;
  int rank = 0, ranks = 1;  ///< MPI partition of the chunks
};

/// Candidates per scene of @p session (1 + 2 + (max_calls - 1) + scales x per_scale).
int candidatesPerScene(const deploy::Session& session);

/// Collects this rank's missing chunks into job.parts (finished ones are checked and kept).
/// @p progress (may be empty) gets (scenes done by this rank, this rank's scenes).
/// Returns the number of chunks computed now.
int collectLabels(const deploy::Session& session, const LabelJob& job,
                  const std::function<void(int, int)>& progress = {});

/// Joins every chunk of @p job in order into one dataset; InputError if one is missing, corrupt
/// or made from other inputs.
critic::LabelDataset mergeLabels(const deploy::Session& session, const LabelJob& job);

/// `talon dataset critic` on this process of @p partition (its rank and size fill @p job's):
/// with @p restart the lead rank first discards the finished chunks; unless @p merge_only,
/// this rank's missing chunks are collected; the lead rank then merges every chunk (after every
/// rank is done) and returns the dataset; the other ranks return an empty one. @p note gets
/// one line of news per rank; @p progress gets ("scenes", done, total).
critic::LabelDataset runLabelCollection(
    const deploy::Session& session, LabelJob job, const learn::Partition& partition, bool restart,
    bool merge_only, const std::function<void(const std::string&)>& note = {},
    const std::function<void(const std::string&, int, int)>& progress = {});

/// "N scenes, M candidates: P passed, F flown, C complete (x % of flown); data hash H".
std::string labelSummary(const critic::LabelDataset& d);

}  // namespace talon::experiments
