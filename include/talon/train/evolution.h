/// @file
/// Online Evolution (`subsec:online_evolution`): CEM-style evolution of the trajectory prior
/// with the deployed optimizer as judge. Per round the prior is fixed; for each new condition
/// the nominal candidate mu = f(c) and K_t - 1 Gaussian samples N(mu, sigma_t^2 I) in
/// normalized space are optimized; candidates with J <= tau_J form the retained set; the
/// lowest-J one is the elite and its optimizer input the target; while the elite needs more
/// than tau_iter iterations the optimizer is restarted from its own result (up to a call
/// limit) and the first input that meets both targets replaces the target; targets enter a
/// replay buffer, and the prior takes regression steps on it. A checkpoint after every round
/// lets a killed run resume and end with the same model.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "talon/core/schema.h"
#include "talon/learn/dataset.h"
#include "talon/learn/evolution_settings.h"
#include "talon/learn/execution_gate.h"
#include "talon/learn/partition.h"
#include "talon/learn/prior.h"
#include "talon/planner/pipeline.h"

namespace talon::train {

/// Statistics of one round.
struct RoundStats {
  int round = 0;                         ///< 0-based
  int candidates = 0;                    ///< K_t
  double sigma = 0.0;                    ///< sigma_t
  int selected = 0;                      ///< targets added this round
  double nominal_mean_objective = 0.0;   ///< mean J of the nominal candidates (before the update)
  double nominal_pass_rate = 0.0;        ///< their pass rate
  double nominal_mean_iterations = 0.0;  ///< their mean iterations
  int buffer = 0;                        ///< replay buffer size after the round
  int total_selected = 0;                ///< targets selected in all rounds so far
  int gate_calls = 0;                    ///< learn::ExecutionGate::accept calls this round
  double gate_nominal_rate = 0.0;        ///< accepted nominal candidates / passed ones
};

/// The progress detail of round @p r: K, sigma, the nominal candidates' J, pass rate and
/// iterations, and the flights of an active @p gate.
std::string roundLine(const RoundStats& r, const learn::ExecutionGate& gate);

/// The state of an evolution between rounds (what a checkpoint's manifest records).
struct Checkpoint {
  int next_round = 0;               ///< rounds done
  int selected = 0;                 ///< targets selected so far (not the capped buffer size)
  std::vector<RoundStats> history;  ///< one entry per round done
};

/// Writes the checkpoint of @p state into @p dir: the prior and the replay buffer under new
/// per-round names, then the manifest state.json (atomically, the commit point) naming them
/// with @p inputs (the run's fingerprint), then removes the files of earlier rounds. A kill at
/// any moment leaves the previous or the new consistent state.
void writeCheckpoint(const std::string& dir, const std::string& inputs, const Checkpoint& state,
                     const learn::TrajectoryPrior& prior, learn::TrajectoryDataset* buffer);
/// Reads the checkpoint in @p dir (none: std::nullopt; @p start_over discards it); refuses one
/// whose fingerprint is not @p inputs or whose files do not match the manifest.
std::optional<Checkpoint> readCheckpoint(const std::string& dir, const std::string& inputs,
                                         bool start_over, learn::TrajectoryPrior* prior,
                                         learn::TrajectoryDataset* buffer);

/// Runs Online Evolution from @p prior until settings.selected_target targets were selected.
/// With a non-empty @p checkpoint_dir, a checkpoint is written after every round and an
/// existing one of the same run is resumed (a resumed run gives the uninterrupted result bit
/// for bit); @p start_over discards it. @p report (may be empty) is called after every round.
learn::TrajectoryPrior evolve(const learn::TrajectoryPrior& prior,
                              const planner::Pipeline& pipeline,
                              const learn::EvolutionSettings& settings, int threads,
                              const std::string& checkpoint_dir, std::vector<RoundStats>* history,
                              const std::function<void(const RoundStats&)>& report = {},
                              const learn::Partition& partition = {}, bool start_over = false,
                              const learn::ExecutionGate& gate = {});

/// Replaces the offline training's metadata of @p online (evolved from @p offline, loaded from
/// @p from_path) by the evolution's: kind, processes, source model and its data hash, selected
/// inputs, rounds and seed; with an active @p gate, the gate and the evolution file
/// @p evolution_file.
void markOnline(learn::TrajectoryPrior* online, const learn::TrajectoryPrior& offline,
                const std::string& from_path, const learn::EvolutionSettings& settings,
                const std::vector<RoundStats>& history, int processes,
                const learn::ExecutionGate& gate = {}, const std::string& evolution_file = "");

}  // namespace talon::train
