#include "talon/train/evolution.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "talon/core/config.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/parallel.h"
#include "talon/core/rng.h"
#include "talon/opt/optimizer.h"
#include "talon/train/trainer.h"

namespace talon::learn {

namespace {
double schedule(const std::vector<double>& values, int t, int rounds) {
  if (values.size() == 1 || rounds <= 1) return values.front();
  const double s =
      std::clamp(static_cast<double>(t) / (rounds - 1), 0.0, 1.0) * (values.size() - 1);
  const std::size_t i = std::min(static_cast<std::size_t>(s), values.size() - 2);
  return values[i] + (s - i) * (values[i + 1] - values[i]);
}
}  // namespace

int EvolutionSettings::candidatesAt(int t) const {
  std::vector<double> k(candidates.begin(), candidates.end());
  return std::max(1, static_cast<int>(std::lround(schedule(k, t, schedule_rounds))));
}

double EvolutionSettings::sigmaAt(int t) const {
  return schedule(sigma, t, schedule_rounds);
}

TALON_DEFINE_SCHEMA(EvolutionSettings, TALON_EVOLUTION_FIELDS)

void EvolutionSettings::validate(const std::string& source) const {
  schema().validate(*this, source);
}

EvolutionSettings loadEvolutionSettings(const std::string& path) {
  return EvolutionSettings::schema().load(path);
}

void markOnline(TrajectoryPrior* online, const TrajectoryPrior& offline,
                const std::string& from_path, const EvolutionSettings& s,
                const std::vector<RoundStats>& history, int processes) {
  auto& meta = online->metadata();
  for (const char* key : {"epochs", "best_epoch", "validation_mse", "data_file"})
    meta.erase(key);  // the offline training's, not this model's
  meta["kind"] = "online";
  meta["processes"] = std::to_string(processes);
  meta["from"] = std::filesystem::path(from_path).filename().string();
  meta["from_data_hash"] =
      offline.metadata().count("data_hash") ? offline.metadata().at("data_hash") : "";
  meta["selected"] = std::to_string(history.empty() ? 0 : history.back().buffer);
  meta["rounds"] = std::to_string(history.size());
  meta["seed"] = std::to_string(s.seed);
}

std::string defaultEvolutionPath() {
  return std::string(TALON_SOURCE_DIR) + "/config/evolution.yaml";
}

TrajectoryPrior evolve(const TrajectoryPrior& start, const planner::Pipeline& pipeline,
                       const EvolutionSettings& s, int threads, const std::string& checkpoint_dir,
                       std::vector<RoundStats>* history,
                       const std::function<void(const RoundStats&)>& report,
                       const Partition& partition) {
  s.validate();
  const traj::ZLayout layout = pipeline.layout();
  const int dim = layout.size();
  TrajectoryPrior prior = start;
  // z0 = selected input u_dagger, u_star = its optimized result.
  TrajectoryDataset buffer = TrajectoryDataset::empty(dim);
  int round = 0;
  std::vector<RoundStats> done;
  const std::string state_path = checkpoint_dir + "/state.json";
  if (!checkpoint_dir.empty()) {
    std::filesystem::create_directories(checkpoint_dir);
    if (std::filesystem::exists(state_path)) {
      const nlohmann::json st = nlohmann::json::parse(readFile(state_path));
      if (st.value("seed", 0ull) != s.seed)
        throw InputError(state_path + ": checkpoint of another seed");
      round = st["next_round"].get<int>();
      prior = TrajectoryPrior::load(checkpoint_dir + "/prior.safetensors");
      buffer = TrajectoryDataset::load(checkpoint_dir + "/buffer.h5");
      for (const auto& h : st["history"])
        done.push_back({h["round"], h["candidates"], h["sigma"], h["selected"],
                        h["nominal_mean_objective"], h["nominal_pass_rate"],
                        h["nominal_mean_iterations"], h["buffer"]});
    }
  }
  const planner::PlanOptions no_inspection{false};
  int total_selected = buffer.size();
  while (total_selected < s.selected_target) {
    const int k_t = s.candidatesAt(round);
    const double sigma_t = s.sigmaAt(round);
    const int n = s.conditions_per_round;
    // The round's prior (fixed within the round) and its Gaussian samples.
    const planner::PriorInitializer nominal(prior, layout, "online");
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
    };
    std::vector<Result> results(n);
    parallelFor(
        n, threads, [&] { return pipeline.makeWorkspace(); },
        [&](opt::WholeBodyProblem& workspace, int i) {
          if (i % partition.size != partition.rank) return;  // another rank's condition
          Result& r = results[i];
          r.c = pipeline.sampleCondition(s.seed * 1000003ull + round, i);
          const planner::InitResult mu = nominal.initialize(r.c);
          Rng rng = Rng::forStream(s.seed ^ 0xC0FFEEull,
                                   static_cast<std::uint64_t>(round) * 100003ull + i);
          double best_j = std::numeric_limits<double>::infinity();
          VecX best_input, best_output;
          int best_iter = 0;
          for (int j = 0; j < k_t; ++j) {
            const planner::InitResult guess = j == 0 ? mu : sampler.perturb(mu, rng);
            const opt::OptimizationResult res =
                pipeline.planFrom(r.c, guess, workspace, no_inspection).optimization;
            if (j == 0) {
              r.nominal_objective = res.objective;
              r.nominal_passed = res.passed;
              r.nominal_iterations = res.iterations;
            }
            if (res.passed && res.objective < best_j) {
              best_j = res.objective;
              best_input = guess.z;
              best_output = res.z;
              best_iter = res.iterations;
            }
          }
          if (!std::isfinite(best_j)) return;  // empty retained set: no target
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
      const int width = 6 + 1 + 2 * dim + 5;
      std::vector<double> packed(static_cast<std::size_t>(n) * width, 0.0);
      for (int i = 0; i < n; ++i) {
        if (i % partition.size != partition.rank) continue;
        const Result& r = results[i];
        double* p = packed.data() + static_cast<std::size_t>(i) * width;
        const VecX c = r.c.vector();
        for (int k = 0; k < 6; ++k)
          p[k] = c[k];
        p[6] = r.selected ? 1.0 : 0.0;
        for (int k = 0; k < dim && r.selected; ++k) {
          p[7 + k] = r.input[k];
          p[7 + dim + k] = r.output[k];
        }
        double* tail = p + 7 + 2 * dim;
        tail[0] = r.objective;
        tail[1] = r.iterations;
        tail[2] = r.nominal_objective;
        tail[3] = r.nominal_passed ? 1.0 : 0.0;
        tail[4] = r.nominal_iterations;
      }
      partition.share(&packed);
      for (int i = 0; i < n; ++i) {
        const double* p = packed.data() + static_cast<std::size_t>(i) * width;
        Result& r = results[i];
        r.c = scene::Condition::fromVector(Eigen::Map<const Vec6>(p));
        r.selected = p[6] > 0.5;
        r.input = Eigen::Map<const VecX>(p + 7, dim);
        r.output = Eigen::Map<const VecX>(p + 7 + dim, dim);
        const double* tail = p + 7 + 2 * dim;
        r.objective = tail[0];
        r.iterations = static_cast<int>(tail[1]);
        r.nominal_objective = tail[2];
        r.nominal_passed = tail[3] > 0.5;
        r.nominal_iterations = static_cast<int>(tail[4]);
      }
    }

    RoundStats stats;
    stats.round = round;
    stats.candidates = k_t;
    stats.sigma = sigma_t;
    for (const Result& r : results) {
      stats.nominal_mean_objective += r.nominal_objective / n;
      stats.nominal_pass_rate += static_cast<double>(r.nominal_passed) / n;
      stats.nominal_mean_iterations += static_cast<double>(r.nominal_iterations) / n;
      if (!r.selected) continue;
      ++stats.selected;
      buffer.append(r.c.vector(), r.input, r.output, r.objective, r.iterations);
    }
    total_selected += stats.selected;
    buffer.dropOldest(buffer.size() - s.buffer_capacity);
    stats.buffer = buffer.size();
    // Regression on the replay buffer: the selected optimizer inputs are the targets.
    if (buffer.size() > 0 && s.update_steps > 0)
      prior = updatePrior(prior, buffer.c, buffer.z0, s.update_steps, s.batch_size, s.learning_rate,
                          s.weight_decay, s.dropout, s.seed * 7919ull + round, 2);
    done.push_back(stats);
    ++round;
    if (!checkpoint_dir.empty() && partition.rank == 0) {
      buffer.attributes["kind"] =
          "online-evolution replay buffer (z0 = selected input, u_star = its result)";
      prior.save(checkpoint_dir + "/prior.safetensors");
      buffer.save(checkpoint_dir + "/buffer.h5");
      nlohmann::json st{{"seed", s.seed}, {"next_round", round}, {"selected", total_selected}};
      st["history"] = nlohmann::json::array();
      for (const RoundStats& h : done)
        st["history"].push_back({{"round", h.round},
                                 {"candidates", h.candidates},
                                 {"sigma", h.sigma},
                                 {"selected", h.selected},
                                 {"nominal_mean_objective", h.nominal_mean_objective},
                                 {"nominal_pass_rate", h.nominal_pass_rate},
                                 {"nominal_mean_iterations", h.nominal_mean_iterations},
                                 {"buffer", h.buffer}});
      writeFileAtomic(state_path, st.dump(1) + "\n");
    }
    if (report) report(stats);
  }
  if (history != nullptr) *history = done;
  return prior;
}

}  // namespace talon::learn
