#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "mpi_partition.h"
#include "planner_setup.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/parallel.h"
#include "talon/learn/dataset.h"
#include "talon/learn/evolution.h"
#include "talon/learn/prior.h"
#include "talon/learn/trainer.h"
#include "talon/opt/inspection.h"
#include "talon/opt/optimizer.h"

namespace talon::cli {

namespace {

// ---------------------------------------------------------------- dataset offline
struct DatasetOptions {
  PlannerFiles files;
  int conditions = 5000;
  std::uint64_t seed = 100;
  std::string out;
  int jobs = 0;
};

void runDataset(const DatasetOptions& o) {
  if (o.conditions < 1) throw InputError("--conditions must be >= 1");
  const PlannerSetup setup = PlannerSetup::load(o.files);
  const init::HeuristicInitializer heuristic(setup.robot, setup.scene, setup.heuristic,
                                             setup.optimizer.pieces,
                                             setup.optimizer.grasp_waypoint);
  struct Row {
    bool keep = false;
    VecX c, z0, z;
    double j = 0.0;
    int it = 0;
  };
  std::vector<Row> rows(o.conditions);
  std::atomic<int> done{0};
  const auto start = std::chrono::steady_clock::now();
  parallelFor(
      o.conditions, threadCount(o.jobs),
      [&] { return opt::WholeBodyProblem(setup.robot, setup.scene, setup.optimizer); },
      [&](opt::WholeBodyProblem& problem, int k) {
        const scene::Condition c = scene::sampleCondition(setup.scene.conditions, o.seed, k);
        problem.setCondition(c);
        const init::HeuristicResult h = heuristic.initialize(problem.start(), problem.end());
        if (h.ok) {
          const opt::OptimizationResult r = opt::optimize(problem, h.z);
          rows[k] = {r.passed, c.vector(), h.z, r.z, r.objective, r.iterations};
        }
        const int d = ++done;
        if (d % 50 == 0 || d == o.conditions) {
          const double el =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          std::cerr << fmt::format("\rdataset: {}/{} conditions, ETA {:.0f} s ", d, o.conditions,
                                   el / d * (o.conditions - d))
                    << std::flush;
        }
      });
  std::cerr << "\n";
  learn::TrajectoryDataset d;
  int kept = 0;
  for (const Row& r : rows)
    kept += r.keep;
  d.c.resize(kept, 6);
  d.z0.resize(kept, 36);
  d.u_star.resize(kept, 36);
  d.objective.resize(kept);
  d.iterations.resize(kept);
  int i = 0;
  for (const Row& r : rows)
    if (r.keep) {
      d.c.row(i) = r.c.transpose();
      d.z0.row(i) = r.z0.transpose();
      d.u_star.row(i) = r.z.transpose();
      d.objective[i] = r.j;
      d.iterations[i] = r.it;
      ++i;
    }
  d.attributes = {
      {"kind", "offline: heuristic -> optimizer, kept J <= tau_J"},
      {"seed", std::to_string(o.seed)},
      {"conditions", std::to_string(o.conditions)},
      {"tau_J", fmt::format("{}", setup.optimizer.tau_J)},
      {"command", fmt::format("talon dataset offline --conditions {} --seed {} --out {}",
                              o.conditions, o.seed, o.out)},
      {"project_version", TALON_VERSION}};
  d.save(o.out);
  std::cout << fmt::format("{} of {} conditions kept (J <= tau_J {}), data hash {} -> {}\n", kept,
                           o.conditions, setup.optimizer.tau_J, d.hash(), o.out);
}

// ---------------------------------------------------------------- train prior
struct TrainOptions {
  std::string data, out;
  learn::PriorTrainSettings settings;
};

void runTrain(const TrainOptions& o) {
  const learn::TrajectoryDataset d = learn::TrajectoryDataset::load(o.data);
  if (d.size() < 10)
    throw InputError(o.data + ": needs at least 10 rows, has " + std::to_string(d.size()));
  learn::PriorTrainReport report;
  learn::TrajectoryPrior prior =
      learn::trainPrior(d.c, d.u_star, o.settings, &report, [&](int e, int n) {
        if (e % 10 == 0 || e == n)
          std::cerr << fmt::format("\rtrain: epoch {}/{} (stops early)", e, n) << std::flush;
      });
  std::cerr << "\n";
  prior.metadata() = {{"kind", "offline"},
                      {"data_hash", d.hash()},
                      {"data_file", std::filesystem::path(o.data).filename().string()},
                      {"seed", std::to_string(o.settings.seed)},
                      {"epochs", std::to_string(report.epochs)},
                      {"best_epoch", std::to_string(report.best_epoch)},
                      {"validation_mse", fmt::format("{:.6g}", report.validation_loss)},
                      {"command", fmt::format("talon train prior --data {} --out {} --seed {}",
                                              o.data, o.out, o.settings.seed)}};
  prior.save(o.out);
  std::cout << fmt::format(
      "{} rows, {} epochs (best {}), train MSE {:.4f}, validation MSE {:.4f} -> {}\n", d.size(),
      report.epochs, report.best_epoch, report.train_loss, report.validation_loss, o.out);
}

// ---------------------------------------------------------------- evolve
struct EvolveOptions {
  PlannerFiles files;
  std::string evolution = learn::defaultEvolutionPath();
  std::string from, out, checkpoint;
  int selected = 0;
  int jobs = 0;
};

void runEvolve(const EvolveOptions& o) {
  const PlannerSetup setup = PlannerSetup::load(o.files);
  learn::EvolutionSettings s = learn::loadEvolutionSettings(o.evolution);
  if (o.selected > 0) s.selected_target = o.selected;
  const learn::TrajectoryPrior offline = learn::TrajectoryPrior::load(o.from);
  const std::string checkpoint = o.checkpoint.empty() ? o.out + ".checkpoint" : o.checkpoint;
  const learn::Partition partition = processPartition();
  const bool lead = partition.rank == 0;  // only rank 0 reports and writes
  const auto start = std::chrono::steady_clock::now();
  int selected = 0;
  std::vector<learn::RoundStats> history;
  learn::TrajectoryPrior online = learn::evolve(
      offline, setup.robot, setup.scene, setup.optimizer, s, threadCount(o.jobs), checkpoint,
      &history,
      [&](const learn::RoundStats& r) {
        if (!lead) return;
        selected = r.buffer;
        const double el =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::cerr
            << fmt::format(
                   "\rround {:3d}: K {} sigma {:.2f}, nominal J {:.1f} pass {:.0f} % iter {:.0f}; "
                   "selected {}/{} ETA {:.0f} s   ",
                   r.round, r.candidates, r.sigma, r.nominal_mean_objective,
                   100 * r.nominal_pass_rate, r.nominal_mean_iterations, r.buffer,
                   s.selected_target,
                   selected > 0 ? el / selected * std::max(0, s.selected_target - selected) : 0.0)
            << std::flush;
      },
      partition);
  if (!lead) return;
  std::cerr << "\n";
  for (const char* key : {"epochs", "best_epoch", "validation_mse", "data_file"})
    online.metadata().erase(key);  // the offline training's, not this model's
  online.metadata()["kind"] = "online";
  online.metadata()["processes"] = std::to_string(partition.size);
  online.metadata()["from"] = std::filesystem::path(o.from).filename().string();
  online.metadata()["from_data_hash"] =
      offline.metadata().count("data_hash") ? offline.metadata().at("data_hash") : "";
  online.metadata()["selected"] = std::to_string(history.empty() ? 0 : history.back().buffer);
  online.metadata()["rounds"] = std::to_string(history.size());
  online.metadata()["seed"] = std::to_string(s.seed);
  online.metadata()["command"] = fmt::format("talon evolve --from {} --selected {} --out {}",
                                             o.from, s.selected_target, o.out);
  online.save(o.out);
  std::cout << fmt::format("{} rounds, {} selected inputs -> {}\n", history.size(),
                           history.empty() ? 0 : history.back().buffer, o.out);
}

// ---------------------------------------------------------------- eval init
struct EvalOptions {
  PlannerFiles files;
  std::string methods = "heuristic,offline,online";
  std::string offline = std::string(TALON_SOURCE_DIR) + "/models/prior-offline.safetensors";
  std::string online = std::string(TALON_SOURCE_DIR) + "/models/prior-online.safetensors";
  int conditions = 1000;
  std::uint64_t seed = 900;
  std::string out = "out/eval_init.json";
  int jobs = 0;
};

void runEval(const EvalOptions& o) {
  const PlannerSetup setup = PlannerSetup::load(o.files);
  std::vector<std::string> methods;
  for (std::size_t a = 0; a <= o.methods.size();) {
    const std::size_t b = std::min(o.methods.find(',', a), o.methods.size());
    methods.push_back(o.methods.substr(a, b - a));
    a = b + 1;
  }
  const init::HeuristicInitializer heuristic(setup.robot, setup.scene, setup.heuristic,
                                             setup.optimizer.pieces,
                                             setup.optimizer.grasp_waypoint);
  nlohmann::ordered_json out{
      {"conditions", o.conditions}, {"seed", o.seed}, {"tau_J", setup.optimizer.tau_J}};
  std::string md = fmt::format(
      "| method | pass (J <= tau_J) | usable | median J | median iterations | median solve [ms] | "
      "p90 solve [ms] | grasp position error p50 / p90 [mm] "
      "|\n|---|---|---|---|---|---|---|---|\n");
  for (const std::string& method : methods) {
    std::unique_ptr<learn::TrajectoryPrior> prior;
    if (method == "offline" || method == "online")
      prior = std::make_unique<learn::TrajectoryPrior>(
          learn::TrajectoryPrior::load(method == "offline" ? o.offline : o.online));
    else if (method != "heuristic")
      throw InputError("--methods: unknown method '" + method + "' (heuristic, offline, online)");
    struct Row {
      bool passed = false, usable = false;
      double j = 0, ms = 0, pos = 0, vel = 0, dir = 0;
      int it = 0;
    };
    std::vector<Row> rows(o.conditions);
    parallelFor(
        o.conditions, threadCount(o.jobs),
        [&] { return opt::WholeBodyProblem(setup.robot, setup.scene, setup.optimizer); },
        [&](opt::WholeBodyProblem& problem, int k) {
          const scene::Condition c = scene::sampleCondition(setup.scene.conditions, o.seed, k);
          problem.setCondition(c);
          VecX z0;
          if (prior)
            z0 = prior->predict(c.vector());
          else {
            const init::HeuristicResult h = heuristic.initialize(problem.start(), problem.end());
            if (!h.ok) return;
            z0 = h.z;
          }
          const opt::OptimizationResult r = opt::optimize(problem, z0);
          Row& row = rows[k];
          row.passed = r.passed;
          row.usable = opt::inspect(problem, r.z, 1e-3).usable;
          row.j = r.objective;
          row.ms = r.solve_ms;
          row.pos = r.grasp.position_m;
          row.vel = r.grasp.velocity_m_s;
          row.dir = r.grasp.thrust_direction_deg;
          row.it = r.iterations;
        });
    std::vector<double> js, its, ms, pos, vel, dir;
    int passed = 0, usable = 0;
    for (const Row& r : rows) {
      passed += r.passed;
      usable += r.usable;
      js.push_back(r.j);
      its.push_back(r.it);
      ms.push_back(r.ms);
      pos.push_back(r.pos);
      vel.push_back(r.vel);
      dir.push_back(r.dir);
    }
    const double n = o.conditions;
    out["methods"][method] = {{"pass_rate", passed / n},
                              {"usable_rate", usable / n},
                              {"median_objective", percentile(js, 0.5)},
                              {"median_iterations", percentile(its, 0.5)},
                              {"median_solve_ms", percentile(ms, 0.5)},
                              {"p90_solve_ms", percentile(ms, 0.9)},
                              {"grasp_position_error_m",
                               {{"p50", percentile(pos, 0.5)},
                                {"p90", percentile(pos, 0.9)},
                                {"p99", percentile(pos, 0.99)}}},
                              {"grasp_velocity_error_m_s",
                               {{"p50", percentile(vel, 0.5)},
                                {"p90", percentile(vel, 0.9)},
                                {"p99", percentile(vel, 0.99)}}},
                              {"grasp_thrust_direction_error_deg",
                               {{"p50", percentile(dir, 0.5)},
                                {"p90", percentile(dir, 0.9)},
                                {"p99", percentile(dir, 0.99)}}},
                              {"iterations", its},
                              {"objectives", js}};
    md += fmt::format(
        "| {} | {:.2f} % | {:.2f} % | {:.1f} | {:.0f} | {:.2f} | {:.2f} | {:.2f} / {:.2f} |\n",
        method, 100 * passed / n, 100 * usable / n, percentile(js, 0.5), percentile(its, 0.5),
        percentile(ms, 0.5), percentile(ms, 0.9), 1e3 * percentile(pos, 0.5),
        1e3 * percentile(pos, 0.9));
    std::cerr << "eval: " << method << " done\n";
  }
  std::filesystem::create_directories(std::filesystem::path(o.out).parent_path().empty()
                                          ? "."
                                          : std::filesystem::path(o.out).parent_path());
  writeFileAtomic(o.out, out.dump(1) + "\n");
  const std::string md_path = o.out.substr(0, o.out.rfind('.')) + ".md";
  writeFileAtomic(md_path, md);
  std::cout << md;
  const std::string png = o.out.substr(0, o.out.rfind('.')) + ".png";
  const std::string command = fmt::format("/usr/bin/python3 '{}/tools/plot_eval_init.py' '{}' '{}'",
                                          TALON_SOURCE_DIR, o.out, png);
  if (std::system(command.c_str()) != 0)
    throw InputError("the eval plotter failed (needs matplotlib)");
  std::cout << "wrote " << o.out << ", " << md_path << ", " << png << "\n";
}

}  // namespace

void registerLearnCommands(CLI::App& app) {
  auto d = std::make_shared<DatasetOptions>();
  CLI::App* dataset = app.add_subcommand("dataset", "Datasets of optimized trajectories");
  dataset->require_subcommand(1);
  CLI::App* off = dataset->add_subcommand(
      "offline", "Heuristic -> optimizer on N conditions; keep J <= tau_J (HDF5)");
  d->files.addOptions(off);
  off->add_option("--conditions", d->conditions, "Number of conditions")->capture_default_str();
  off->add_option("--seed", d->seed, "Condition seed")->capture_default_str();
  off->add_option("--out", d->out, "Output HDF5 file")->required();
  off->add_option("--jobs", d->jobs, "Threads (default: all cores)");
  off->callback([d] { runDataset(*d); });

  auto t = std::make_shared<TrainOptions>();
  CLI::App* train = app.add_subcommand("train", "Train learned components");
  train->require_subcommand(1);
  CLI::App* prior = train->add_subcommand(
      "prior", "Offline Supervised Learning of the trajectory prior (LibTorch)");
  prior->add_option("--data", t->data, "Dataset (talon dataset offline)")->required();
  prior->add_option("--out", t->out, "Output model (safetensors)")->required();
  prior->add_option("--seed", t->settings.seed, "Seed")->capture_default_str();
  prior->add_option("--epochs", t->settings.max_epochs, "Epoch limit")->capture_default_str();
  prior->add_option("--patience", t->settings.patience, "Early-stopping patience")
      ->capture_default_str();
  prior->callback([t] { runTrain(*t); });

  auto e = std::make_shared<EvolveOptions>();
  CLI::App* evolve =
      app.add_subcommand("evolve", "Online Evolution of the prior with the optimizer as judge");
  e->files.addOptions(evolve);
  evolve->add_option("--evolution", e->evolution, "Evolution settings (YAML)")
      ->capture_default_str();
  evolve->add_option("--from", e->from, "Starting prior (the Offline model)")->required();
  evolve->add_option("--selected", e->selected,
                     "Selected optimizer inputs to collect (default: the config's)");
  evolve->add_option("--out", e->out, "Output model (safetensors)")->required();
  evolve->add_option("--checkpoint", e->checkpoint,
                     "Checkpoint directory (default: OUT.checkpoint); resumed if present");
  evolve->add_option("--jobs", e->jobs, "Threads (default: all cores)");
  evolve->callback([e] { runEvolve(*e); });

  auto v = std::make_shared<EvalOptions>();
  CLI::App* eval = app.add_subcommand("eval", "Evaluations");
  eval->require_subcommand(1);
  CLI::App* ei = eval->add_subcommand("init", "Compare initializers on the same fresh conditions");
  v->files.addOptions(ei);
  ei->add_option("--methods", v->methods, "Comma-separated: heuristic, offline, online")
      ->capture_default_str();
  ei->add_option("--offline", v->offline, "Offline prior")->capture_default_str();
  ei->add_option("--online", v->online, "Online prior")->capture_default_str();
  ei->add_option("--conditions", v->conditions, "Number of conditions")->capture_default_str();
  ei->add_option("--seed", v->seed, "Condition seed (disjoint from training)")
      ->capture_default_str();
  ei->add_option("--out", v->out, "Output JSON (a .md table and a .png beside it)")
      ->capture_default_str();
  ei->add_option("--jobs", v->jobs, "Threads (default: all cores)");
  ei->callback([v] { runEval(*v); });
}

}  // namespace talon::cli
