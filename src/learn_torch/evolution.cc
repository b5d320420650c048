#include "talon/learn/evolution.h"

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
#include "talon/learn/trainer.h"
#include "talon/opt/optimizer.h"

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

void EvolutionSettings::validate(const std::string& source) const {
  const FieldCheck c(source);
  c.require(conditions_per_round >= 1, "conditions_per_round", "must be >= 1");
  c.require(selected_target >= 1, "selected_target", "must be >= 1");
  c.require(!candidates.empty(), "candidates", "needs at least one value");
  for (int k : candidates)
    c.require(k >= 1, "candidates", "every K_t must be >= 1");
  c.require(!sigma.empty(), "sigma", "needs at least one value");
  for (double s : sigma)
    c.nonNegative("sigma", s);
  c.require(schedule_rounds >= 1, "schedule_rounds", "must be >= 1");
  c.require(max_calls >= 1, "max_calls", "must be >= 1");
  c.require(tau_iter >= 1, "tau_iter", "must be >= 1");
  c.require(update_steps >= 0, "update_steps", "must be >= 0");
  c.require(batch_size >= 1, "batch_size", "must be >= 1");
  c.positive("learning_rate", learning_rate);
  c.nonNegative("weight_decay", weight_decay);
  c.inRange("dropout", dropout, 0.0, 0.9);
  c.require(buffer_capacity >= 1, "buffer_capacity", "must be >= 1");
}

EvolutionSettings loadEvolutionSettings(const std::string& path) {
  YamlReader r = YamlReader::fromFile(path);
  EvolutionSettings s;
  r.read("conditions_per_round", s.conditions_per_round);
  r.read("selected_target", s.selected_target);
  r.read("schedule_rounds", s.schedule_rounds);
  r.read("max_calls", s.max_calls);
  r.read("tau_iter", s.tau_iter);
  r.read("update_steps", s.update_steps);
  r.read("batch_size", s.batch_size);
  r.read("learning_rate", s.learning_rate);
  r.read("weight_decay", s.weight_decay);
  r.read("dropout", s.dropout);
  r.read("buffer_capacity", s.buffer_capacity);
  int seed = static_cast<int>(s.seed);
  r.read("seed", seed);
  s.seed = static_cast<std::uint64_t>(seed);
  Vec3 k(s.candidates[0], s.candidates[1], s.candidates[2]);
  r.read("candidates", k);
  s.candidates = {static_cast<int>(k[0]), static_cast<int>(k[1]), static_cast<int>(k[2])};
  Vec3 sig(s.sigma[0], s.sigma[1], s.sigma[2]);
  r.read("sigma", sig);
  s.sigma = {sig[0], sig[1], sig[2]};
  r.finish();
  s.validate(path);
  return s;
}

std::string defaultEvolutionPath() {
  return std::string(TALON_SOURCE_DIR) + "/config/evolution.yaml";
}

TrajectoryPrior evolve(const TrajectoryPrior& start, const robot::RobotParams& robot,
                       const scene::Scene& scene, const opt::OptimizerSettings& optimizer,
                       const EvolutionSettings& s, int threads, const std::string& checkpoint_dir,
                       std::vector<RoundStats>* history,
                       const std::function<void(const RoundStats&)>& report,
                       const Partition& partition) {
  s.validate();
  TrajectoryPrior prior = start;
  TrajectoryDataset buffer;  // z0 = selected input u_dagger, u_star = its optimized result
  buffer.c.resize(0, 6);
  buffer.z0.resize(0, 36);
  buffer.u_star.resize(0, 36);
  buffer.objective.resize(0);
  buffer.iterations.resize(0);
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
  const int m = optimizer.pieces;
  const int dim = 7 * m - 6;
  int total_selected = buffer.size();
  while (total_selected < s.selected_target) {
    const int k_t = s.candidatesAt(round);
    const double sigma_t = s.sigmaAt(round);
    const int n = s.conditions_per_round;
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
        n, threads, [&] { return opt::WholeBodyProblem(robot, scene, optimizer); },
        [&](opt::WholeBodyProblem& problem, int i) {
          if (i % partition.size != partition.rank) return;  // another rank's condition
          Result& r = results[i];
          r.c = scene::sampleCondition(scene.conditions, s.seed * 1000003ull + round, i);
          problem.setCondition(r.c);
          const VecX c = r.c.vector();
          const VecX mu = prior.predictNormalized(c);
          Rng rng = Rng::forStream(s.seed ^ 0xC0FFEEull,
                                   static_cast<std::uint64_t>(round) * 100003ull + i);
          double best_j = std::numeric_limits<double>::infinity();
          VecX best_input, best_output;
          int best_iter = 0;
          for (int j = 0; j < k_t; ++j) {
            VecX u_hat = mu;
            if (j > 0) u_hat += sigma_t * rng.normalVector(dim);
            const VecX input = prior.normalization().denormalizeZ(u_hat);
            const opt::OptimizationResult res = opt::optimize(problem, input);
            if (j == 0) {
              r.nominal_objective = res.objective;
              r.nominal_passed = res.passed;
              r.nominal_iterations = res.iterations;
            }
            if (res.passed && res.objective < best_j) {
              best_j = res.objective;
              best_input = input;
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
            const opt::OptimizationResult res = opt::optimize(problem, from);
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
      constexpr int kWidth = 84;
      std::vector<double> packed(static_cast<std::size_t>(n) * kWidth, 0.0);
      for (int i = 0; i < n; ++i) {
        if (i % partition.size != partition.rank) continue;
        const Result& r = results[i];
        double* p = packed.data() + static_cast<std::size_t>(i) * kWidth;
        const VecX c = r.c.vector();
        for (int k = 0; k < 6; ++k)
          p[k] = c[k];
        p[6] = r.selected ? 1.0 : 0.0;
        for (int k = 0; k < 36 && r.selected; ++k) {
          p[7 + k] = r.input[k];
          p[43 + k] = r.output[k];
        }
        p[79] = r.objective;
        p[80] = r.iterations;
        p[81] = r.nominal_objective;
        p[82] = r.nominal_passed ? 1.0 : 0.0;
        p[83] = r.nominal_iterations;
      }
      partition.share(&packed);
      for (int i = 0; i < n; ++i) {
        const double* p = packed.data() + static_cast<std::size_t>(i) * kWidth;
        Result& r = results[i];
        r.c = scene::Condition::fromVector(Eigen::Map<const Vec6>(p));
        r.selected = p[6] > 0.5;
        r.input = Eigen::Map<const VecX>(p + 7, 36);
        r.output = Eigen::Map<const VecX>(p + 43, 36);
        r.objective = p[79];
        r.iterations = static_cast<int>(p[80]);
        r.nominal_objective = p[81];
        r.nominal_passed = p[82] > 0.5;
        r.nominal_iterations = static_cast<int>(p[83]);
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
      const int row = buffer.size();
      buffer.c.conservativeResize(row + 1, 6);
      buffer.z0.conservativeResize(row + 1, 36);
      buffer.u_star.conservativeResize(row + 1, 36);
      buffer.objective.conservativeResize(row + 1);
      buffer.iterations.conservativeResize(row + 1);
      buffer.c.row(row) = r.c.vector().transpose();
      buffer.z0.row(row) = r.input.transpose();
      buffer.u_star.row(row) = r.output.transpose();
      buffer.objective[row] = r.objective;
      buffer.iterations[row] = r.iterations;
    }
    total_selected += stats.selected;
    if (buffer.size() > s.buffer_capacity) {  // drop the oldest
      const int drop = buffer.size() - s.buffer_capacity;
      auto tail = [&](auto& mat) { mat = mat.bottomRows(mat.rows() - drop).eval(); };
      tail(buffer.c);
      tail(buffer.z0);
      tail(buffer.u_star);
      buffer.objective = buffer.objective.tail(buffer.objective.size() - drop).eval();
      buffer.iterations = buffer.iterations.tail(buffer.iterations.size() - drop).eval();
    }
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
