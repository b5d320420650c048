#include "talon/train/evolution.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <set>

#include "talon/core/checksum.h"
#include "talon/core/config.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/parallel.h"
#include "talon/core/paths.h"
#include "talon/core/rng.h"
#include "talon/opt/optimizer.h"
#include "talon/train/trainer.h"

namespace talon::train {

std::string roundLine(const RoundStats& r, const learn::ExecutionGate& gate) {
  return fmt::format(
             "round {}: K {} sigma {:.2f}, nominal J {:.1f} pass {:.0f} % iterations {:.0f}",
             r.round, r.candidates, r.sigma, r.nominal_mean_objective, 100 * r.nominal_pass_rate,
             r.nominal_mean_iterations) +
         (gate.active() ? fmt::format(", {} flights", r.gate_calls) : "");
}

void markOnline(learn::TrajectoryPrior* online, const learn::TrajectoryPrior& offline,
                const std::string& from_path, const learn::EvolutionSettings& s,
                const std::vector<RoundStats>& history, int processes,
                const learn::ExecutionGate& gate, const std::string& evolution_file) {
  auto& meta = online->metadata();
  for (const char* key : {"epochs", "best_epoch", "validation_mse", "data_file"})
    meta.erase(key);  // the offline training's, not this model's
  meta["kind"] = "online";
  meta["processes"] = std::to_string(processes);
  meta["from"] = std::filesystem::path(from_path).filename().string();
  meta["from_data_hash"] =
      offline.metadata().count("data_hash") ? offline.metadata().at("data_hash") : "";
  meta["selected"] = std::to_string(history.empty() ? 0 : history.back().total_selected);
  meta["rounds"] = std::to_string(history.size());
  meta["seed"] = std::to_string(s.seed);
  if (gate.active()) {
    meta["execution_gate"] = gate.recovery_only ? "execution, recovery only" : "execution";
    meta["evolution_file"] = evolution_file;
  }
}

namespace {

/// What a checkpoint's state depends on: the starting model, the evolution settings (seed and
/// target included) and the planner's robot and optimizer. A resume with other inputs is
/// refused.
std::string evolutionInputs(const learn::TrajectoryPrior& start, const planner::Pipeline& pipeline,
                            const learn::EvolutionSettings& s, const learn::ExecutionGate& gate) {
  Checksum sum;
  sum.add(learn::EvolutionSettings::schema().yaml(s, ""));
  if (gate.active()) sum.add(gate.name + (gate.recovery_only ? "/recovery" : ""));
  sum.add(opt::OptimizerSettings::schema().yaml(pipeline.optimizer(), ""));
  sum.add(robot::RobotParams::schema().yaml(pipeline.robot(), ""));
  for (const auto& layer : start.mlp().layers()) {
    for (Eigen::Index i = 0; i < layer.weight.size(); ++i)
      sum.add(layer.weight.data()[i]);
    for (Eigen::Index i = 0; i < layer.bias.size(); ++i)
      sum.add(layer.bias[i]);
  }
  const learn::Normalization& n = start.normalization();
  for (const VecX* v : {&n.c_mean, &n.c_std, &n.u_mean, &n.u_std})
    for (Eigen::Index i = 0; i < v->size(); ++i)
      sum.add((*v)[i]);
  return sum.hex();
}

nlohmann::json historyJson(const std::vector<RoundStats>& history) {
  nlohmann::json out = nlohmann::json::array();
  for (const RoundStats& h : history)
    out.push_back({{"round", h.round},
                   {"candidates", h.candidates},
                   {"sigma", h.sigma},
                   {"selected", h.selected},
                   {"nominal_mean_objective", h.nominal_mean_objective},
                   {"nominal_pass_rate", h.nominal_pass_rate},
                   {"nominal_mean_iterations", h.nominal_mean_iterations},
                   {"buffer", h.buffer},
                   {"total_selected", h.total_selected}});
  return out;
}

// The files of round r: new names every round, so the state the manifest names is never
// overwritten before the next manifest replaces it.
std::string priorFile(int round) {
  return fmt::format("prior-{:06d}.safetensors", round);
}
std::string bufferFile(int round) {
  return fmt::format("buffer-{:06d}.h5", round);
}

// Removes every file of the folder the manifest does not name (older rounds, temporaries of
// an interrupted write).
void removeStrays(const std::string& dir, const std::set<std::string>& keep) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const bool ours = name.rfind("prior-", 0) == 0 || name.rfind("buffer-", 0) == 0 ||
                      name.rfind("state.json.tmp.", 0) == 0;
    if (ours && !keep.count(name)) std::filesystem::remove(entry.path(), ec);
  }
}

}  // namespace

void writeCheckpoint(const std::string& dir, const std::string& inputs, const Checkpoint& state,
                     const learn::TrajectoryPrior& prior, learn::TrajectoryDataset* buffer) {
  const int round = state.next_round;
  buffer->attributes["kind"] =
      "online-evolution replay buffer (z0 = selected input, u_star = its result)";
  prior.save(dir + "/" + priorFile(round));
  buffer->save(dir + "/" + bufferFile(round));
  const nlohmann::json manifest{{"format", "talon-evolution-checkpoint"},
                                {"version", 2},
                                {"inputs", inputs},
                                {"next_round", round},
                                {"selected", state.selected},
                                {"prior", priorFile(round)},
                                {"buffer", bufferFile(round)},
                                {"buffer_checksum", buffer->checksum()},
                                {"history", historyJson(state.history)}};
  writeFileAtomic(dir + "/state.json", manifest.dump(1) + "\n");  // the commit point
  removeStrays(dir, {priorFile(round), bufferFile(round)});
}

std::optional<Checkpoint> readCheckpoint(const std::string& dir, const std::string& inputs,
                                         bool start_over, learn::TrajectoryPrior* prior,
                                         learn::TrajectoryDataset* buffer) {
  const std::string state_path = dir + "/state.json";
  std::error_code ec;
  if (start_over) {
    std::filesystem::remove(state_path, ec);
    removeStrays(dir, {});
  }
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create the checkpoint folder (" + ec.message() + ")");
  if (!std::filesystem::exists(state_path)) {
    removeStrays(dir, {});
    return std::nullopt;
  }
  const auto refuse = [&](const std::string& why) {
    return InputError(state_path + ": " + why +
                      " (remove the folder or pass --restart to start over)");
  };
  Checkpoint state;
  std::string prior_name, buffer_name, buffer_checksum;
  try {
    const nlohmann::json st = nlohmann::json::parse(readFile(state_path));
    if (st.value("format", "") != "talon-evolution-checkpoint" || st.value("version", 0) != 2)
      throw refuse("not a checkpoint of this Talon version");
    if (st.at("inputs").get<std::string>() != inputs)
      throw refuse(
          "checkpoint of another run (other starting model, evolution settings, target, "
          "seed, robot or optimizer)");
    state.next_round = st.at("next_round").get<int>();
    state.selected = st.at("selected").get<int>();
    prior_name = st.at("prior").get<std::string>();
    buffer_name = st.at("buffer").get<std::string>();
    buffer_checksum = st.at("buffer_checksum").get<std::string>();
    for (const auto& h : st.at("history"))
      state.history.push_back({h.at("round"), h.at("candidates"), h.at("sigma"), h.at("selected"),
                               h.at("nominal_mean_objective"), h.at("nominal_pass_rate"),
                               h.at("nominal_mean_iterations"), h.at("buffer"),
                               h.at("total_selected")});
  } catch (const nlohmann::json::exception& e) {
    throw refuse(std::string("corrupt manifest: ") + e.what());
  }
  if (state.next_round < 1 || state.selected < 0 ||
      static_cast<int>(state.history.size()) != state.next_round ||
      prior_name != priorFile(state.next_round) || buffer_name != bufferFile(state.next_round))
    throw refuse("inconsistent manifest");
  *prior = learn::TrajectoryPrior::load(dir + "/" + prior_name);
  *buffer = learn::TrajectoryDataset::load(dir + "/" + buffer_name);
  if (buffer->checksum() != buffer_checksum)
    throw refuse("the replay buffer is not the one the manifest names");
  removeStrays(dir, {prior_name, buffer_name});
  return state;
}

learn::TrajectoryPrior evolve(const learn::TrajectoryPrior& start,
                              const planner::Pipeline& pipeline, const learn::EvolutionSettings& s,
                              int threads, const std::string& checkpoint_dir,
                              std::vector<RoundStats>* history,
                              const std::function<void(const RoundStats&)>& report,
                              const learn::Partition& partition, bool start_over,
                              const learn::ExecutionGate& gate) {
  s.validate();
  const traj::ZLayout layout = pipeline.layout();
  const int dim = layout.size();
  const int nc = pipeline.scene().conditionSize();
  // A prior this planner cannot use (another task's, another layout) is refused before the
  // checkpoint folder is made.
  planner::PriorInitializer(start, layout, nc, "start");
  learn::TrajectoryPrior prior = start;
  // z0 = selected input u_dagger, u_star = its optimized result.
  learn::TrajectoryDataset buffer = learn::TrajectoryDataset::empty(dim, nc);
  int round = 0;
  int total_selected = 0;
  std::vector<RoundStats> done;
  const std::string inputs = evolutionInputs(start, pipeline, s, gate);
  if (!checkpoint_dir.empty()) {
    const std::optional<Checkpoint> resumed =
        readCheckpoint(checkpoint_dir, inputs, start_over, &prior, &buffer);
    if (resumed) {
      round = resumed->next_round;
      total_selected = resumed->selected;
      done = resumed->history;
    }
  }
  const planner::PlanOptions no_inspection = [] {
    planner::PlanOptions o;
    o.inspect = false;  // by name: a brace list would follow the struct's field order
    return o;
  }();
  // Rounds in a row without a target (a gate that accepts nothing would never end the run).
  constexpr int kMaxIdleRounds = 20;
  int idle_rounds = 0;
  while (total_selected < s.selected_target) {
    const int k_t = s.candidatesAt(round);
    const double sigma_t = s.sigmaAt(round);
    const int n = s.conditions_per_round;
    // The round's prior (fixed within the round) and its Gaussian samples.
    const planner::PriorInitializer nominal(prior, layout, nc, "online");
    planner::Perturbation perturbation;
    perturbation.space = planner::Perturbation::Space::kNormalized;
    perturbation.sigma = sigma_t;
    const planner::PerturbedInitializer sampler(nominal, perturbation, layout);
    struct Result {
      scene::Condition c;
      bool selected = false;
      VecX input, output;
      double objective = 0.0;
      int iterations = 0;
      double nominal_objective = 0.0;
      bool nominal_passed = false;
      int nominal_iterations = 0;
      int gate_calls = 0;
      bool nominal_accepted = false;
    };
    std::vector<Result> results(n);
    parallelFor(
        n, threads, [&] { return pipeline.makeWorkspace(); },
        [&](opt::Workspace& workspace, int i) {
          if (i % partition.size != partition.rank) return;  // another rank's condition
          Result& r = results[i];
          r.c = pipeline.sampleCondition(s.seed * 1000003ull + round, i);
          const planner::InitResult mu = nominal.initialize(r.c);
          Rng rng = Rng::forStream(s.seed ^ 0xC0FFEEull,
                                   static_cast<std::uint64_t>(round) * 100003ull + i);
          struct Retained {
            double objective;
            int iterations, index;
            VecX input, output;
          };
          std::vector<Retained> retained;
          for (int j = 0; j < k_t; ++j) {
            const planner::InitResult guess = j == 0 ? mu : sampler.perturb(mu, rng);
            const opt::OptimizationResult res =
                pipeline.planFrom(r.c, guess, workspace, no_inspection).optimization;
            if (j == 0) {
              r.nominal_objective = res.objective;
              r.nominal_passed = res.passed;
              r.nominal_iterations = res.iterations;
            }
            if (res.passed) retained.push_back({res.objective, res.iterations, j, guess.z, res.z});
          }
          // The elite: the lowest J (the earliest among equal J), or with a gate the lowest J
          // it accepts.
          std::stable_sort(
              retained.begin(), retained.end(),
              [](const Retained& a, const Retained& b) { return a.objective < b.objective; });
          auto stream = [&](int j) {
            return (static_cast<std::uint64_t>(round) * 100003ull + i) * 64ull + j;
          };
          const Retained* elite = retained.empty() ? nullptr : &retained.front();
          if (gate.active()) {
            elite = nullptr;
            if (gate.recovery_only) {
              if (!r.nominal_passed) return;
              const auto nominal = std::find_if(retained.begin(), retained.end(),
                                                [](const Retained& x) { return x.index == 0; });
              ++r.gate_calls;
              r.nominal_accepted = gate.accept(r.c, nominal->output, stream(0));
              if (r.nominal_accepted) return;  // nothing to recover
            }
            for (const Retained& x : retained) {
              if (gate.recovery_only && x.index == 0) continue;
              ++r.gate_calls;
              const bool ok = gate.accept(r.c, x.output, stream(x.index));
              if (x.index == 0) r.nominal_accepted = ok;
              if (ok) {
                elite = &x;
                break;
              }
            }
          }
          if (elite == nullptr) return;  // empty retained set (or none accepted): no target
          const double best_j = elite->objective;
          const VecX best_input = elite->input, best_output = elite->output;
          const int best_iter = elite->iterations;
          r.selected = true;
          r.input = best_input;
          r.output = best_output;
          r.objective = best_j;
          r.iterations = best_iter;
          // Re-optimization while the target needs too many iterations.
          VecX from = best_output;
          for (int call = 1; call < s.max_calls && r.iterations > s.tau_iter; ++call) {
            const opt::OptimizationResult res =
                pipeline
                    .planFrom(r.c, planner::givenGuess(from, "re-optimization"), workspace,
                              no_inspection)
                    .optimization;
            if (res.passed) {
              r.input = from;
              r.output = res.z;
              r.objective = res.objective;
              r.iterations = res.iterations;
            }
            from = res.z;
            if (res.iterations <= s.tau_iter) break;
          }
        });
    if (partition.size > 1) {
      // Pack every result (zeros for other ranks' conditions), sum across ranks, unpack.
      const int width = nc + 1 + 2 * dim + 7;
      std::vector<double> packed(static_cast<std::size_t>(n) * width, 0.0);
      for (int i = 0; i < n; ++i) {
        if (i % partition.size != partition.rank) continue;
        const Result& r = results[i];
        double* p = packed.data() + static_cast<std::size_t>(i) * width;
        const VecX c = r.c.vector();
        for (int k = 0; k < nc; ++k)
          p[k] = c[k];
        p[nc] = r.selected ? 1.0 : 0.0;
        for (int k = 0; k < dim && r.selected; ++k) {
          p[nc + 1 + k] = r.input[k];
          p[nc + 1 + dim + k] = r.output[k];
        }
        double* tail = p + nc + 1 + 2 * dim;
        tail[0] = r.objective;
        tail[1] = r.iterations;
        tail[2] = r.nominal_objective;
        tail[3] = r.nominal_passed ? 1.0 : 0.0;
        tail[4] = r.nominal_iterations;
        tail[5] = r.gate_calls;
        tail[6] = r.nominal_accepted ? 1.0 : 0.0;
      }
      partition.share(&packed);
      for (int i = 0; i < n; ++i) {
        const double* p = packed.data() + static_cast<std::size_t>(i) * width;
        Result& r = results[i];
        r.c = scene::Condition::fromVector(Eigen::Map<const VecX>(p, nc));
        r.selected = p[nc] > 0.5;
        r.input = Eigen::Map<const VecX>(p + nc + 1, dim);
        r.output = Eigen::Map<const VecX>(p + nc + 1 + dim, dim);
        const double* tail = p + nc + 1 + 2 * dim;
        r.objective = tail[0];
        r.iterations = static_cast<int>(tail[1]);
        r.nominal_objective = tail[2];
        r.nominal_passed = tail[3] > 0.5;
        r.nominal_iterations = static_cast<int>(tail[4]);
        r.gate_calls = static_cast<int>(tail[5]);
        r.nominal_accepted = tail[6] > 0.5;
      }
    }

    RoundStats stats;
    stats.round = round;
    stats.candidates = k_t;
    stats.sigma = sigma_t;
    int nominal_passed = 0, nominal_accepted = 0;
    for (const Result& r : results) {
      stats.gate_calls += r.gate_calls;
      nominal_passed += r.nominal_passed;
      nominal_accepted += r.nominal_passed && r.nominal_accepted;
      stats.nominal_mean_objective += r.nominal_objective / n;
      stats.nominal_pass_rate += static_cast<double>(r.nominal_passed) / n;
      stats.nominal_mean_iterations += static_cast<double>(r.nominal_iterations) / n;
      if (!r.selected) continue;
      ++stats.selected;
      buffer.append(r.c.vector(), r.input, r.output, r.objective, r.iterations);
    }
    stats.gate_nominal_rate =
        nominal_passed > 0 ? static_cast<double>(nominal_accepted) / nominal_passed : 0.0;
    idle_rounds = stats.selected > 0 ? 0 : idle_rounds + 1;
    if (idle_rounds >= kMaxIdleRounds)
      throw InputError(fmt::format(
          "evolution: no target selected in {} rounds in a row (round {}){}", kMaxIdleRounds, round,
          gate.active() ? "; the execution gate accepts nothing" : ""));
    total_selected += stats.selected;
    stats.total_selected = total_selected;
    buffer.dropOldest(buffer.size() - s.buffer_capacity);
    stats.buffer = buffer.size();
    // Regression on the replay buffer: the selected optimizer inputs are the targets.
    if (buffer.size() > 0 && s.update_steps > 0)
      prior = updatePrior(prior, buffer.c, buffer.z0, s.update_steps, s.batch_size, s.learning_rate,
                          s.weight_decay, s.dropout, s.seed * 7919ull + round, 2);
    done.push_back(stats);
    ++round;
    if (!checkpoint_dir.empty() && partition.rank == 0)
      writeCheckpoint(checkpoint_dir, inputs, {round, total_selected, done}, prior, &buffer);
    if (report) report(stats);
  }
  if (history != nullptr) *history = done;
  return prior;
}

}  // namespace talon::train
