// Writes seed inputs for the harnesses with Talon's own writers, so the seeds always have the
// current file formats (and whatever checksums they carry): small trajectory priors and
// safetensors files, a tiny critic, small HDF5 datasets, trajectory files of a real plan at
// 10 Hz and 2 Hz, and the outcome and rollout log of flying it (the whole log and a short
// piece of it). Usage: fuzz_make_seeds OUTDIR (writes OUTDIR/<harness>/...). Run by
// scripts/fuzz.sh.
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "seed_plan.h"
#include "talon/core/rng.h"
#include "talon/critic/critic.h"
#include "talon/learn/dataset.h"
#include "talon/learn/mlp.h"
#include "talon/learn/normalization.h"
#include "talon/learn/prior.h"
#include "talon/learn/safetensors.h"
#include "talon/planner/pipeline.h"
#include "talon/planner/trajectory_file.h"
#include "talon/sim/report.h"
#include "talon/sim/simulator.h"

namespace {

using namespace talon;

learn::Layer randomLayer(int out, int in, Rng& rng) {
  learn::Layer l;
  l.weight = MatX(out, in);
  l.bias = VecX(out);
  for (int i = 0; i < out; ++i) {
    l.bias[i] = 0.1 * rng.normal();
    for (int j = 0; j < in; ++j)
      l.weight(i, j) = rng.normal() / std::sqrt(static_cast<double>(in));
  }
  return l;
}

learn::TrajectoryPrior tinyPrior(const std::vector<int>& sizes, const traj::ZLayout& layout,
                                 Rng& rng) {
  std::vector<learn::Layer> layers;
  for (std::size_t i = 0; i + 1 < sizes.size(); ++i)
    layers.push_back(randomLayer(sizes[i + 1], sizes[i], rng));
  learn::Normalization n;
  n.c_mean = VecX::Zero(6);
  n.c_std = VecX::Constant(6, 1.0);
  n.u_mean = VecX::Zero(layout.size());
  n.u_std = VecX::Constant(layout.size(), 0.5);
  n.waypoint_entries = layout.waypointEntries();
  return learn::TrajectoryPrior(learn::Mlp(std::move(layers)), n,
                                {{"kind", "offline"}, {"seed", "1"}, {"command", "fuzz seed"}});
}

// A critic of @p members nets input-4-3 (LayerNorm gain 1, bias 0) on @p inputs features.
critic::Critic tinyCritic(int inputs, int members, Rng& rng) {
  std::vector<critic::CriticNet> nets;
  for (int m = 0; m < members; ++m) {
    const learn::Layer hidden = randomLayer(4, inputs, rng);
    const learn::Layer out = randomLayer(3, 4, rng);
    critic::CriticLayer h{hidden.weight, hidden.bias, VecX::Ones(4), VecX::Zero(4)};
    critic::CriticLayer o{out.weight, out.bias, VecX(), VecX()};
    nets.emplace_back(std::vector<critic::CriticLayer>{h, o});
  }
  critic::Critic c(std::move(nets), VecX::Zero(inputs), VecX::Ones(inputs),
                   critic::FeatureSettings{}, {{"command", "fuzz seed"}});
  critic::CriticCalibration calibration;
  calibration.tau_eac = -0.5;
  calibration.rule = "fuzz seed";
  calibration.complete_rate = 0.9;
  calibration.mean_calls = 1.1;
  c.setCalibration(calibration);
  return c;
}

void writeText(const std::filesystem::path& path, const std::string& text) {
  std::FILE* f = std::fopen(path.string().c_str(), "wb");
  if (f == nullptr || std::fwrite(text.data(), 1, text.size(), f) != text.size() ||
      std::fclose(f) != 0)
    throw std::runtime_error("cannot write " + path.string());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUTDIR\n", argv[0]);
    return 2;
  }
  const std::filesystem::path out = argv[1];
  try {
    for (const char* h : {"prior", "safetensors", "dataset_h5", "trajectory_json", "critic",
                          "outcome_json", "rollout_csv"})
      std::filesystem::create_directories(out / h);
    const planner::Pipeline pipeline = planner::Pipeline::load();
    const traj::ZLayout layout = pipeline.layout();
    const int z = layout.size();
    Rng rng(20240601);

    // Priors: one hidden layer of 4, two of 3; saved by TrajectoryPrior::save.
    const learn::TrajectoryPrior p1 = tinyPrior({6, 4, z}, layout, rng);
    const learn::TrajectoryPrior p2 = tinyPrior({6, 3, 3, z}, layout, rng);
    p1.save((out / "prior" / "tiny-6-4.safetensors").string());
    p2.save((out / "prior" / "tiny-6-3-3.safetensors").string());
    p1.save((out / "safetensors" / "tiny-prior.safetensors").string());

    // A plain container: a vector, a matrix, metadata.
    learn::SafeTensors st;
    st.tensors["v"] = learn::Tensor::fromVector(VecX::LinSpaced(3, -1.0, 1.0));
    st.tensors["m"] = learn::Tensor::fromMatrix(MatX::Identity(2, 3));
    st.metadata["note"] = "fuzz seed";
    st.save((out / "safetensors" / "plain.safetensors").string());

    // A real plan from the heuristic: trajectory files at 100 Hz and 10 Hz, and datasets.
    const scene::Condition c = fuzz::seedCondition();
    const planner::PlanResult plan = fuzz::seedPlan(pipeline);
    // Low sample rates keep the files small (a 100 Hz file of ~230 KB runs ~20 inputs/s).
    planner::writeTrajectoryFile((out / "trajectory_json" / "plan-10hz.json").string(), pipeline,
                                 plan, 10.0);
    planner::writeTrajectoryFile((out / "trajectory_json" / "plan-2hz.json").string(), pipeline,
                                 plan, 2.0);

    learn::TrajectoryDataset d = learn::TrajectoryDataset::empty(z);
    d.append(c.vector(), plan.init.z, plan.optimization.z, plan.optimization.objective,
             plan.optimization.iterations);
    d.attributes["seed"] = "1";
    d.save((out / "dataset_h5" / "one-row.h5").string());
    d.append(-c.vector(), plan.optimization.z, plan.init.z, 2.0 * plan.optimization.objective, 3);
    d.save((out / "dataset_h5" / "two-rows.h5").string());

    // A critic: two members of 4 hidden units on the planner's feature count (6 + |z| + 48).
    tinyCritic(6 + z + 48, 2, rng).save((out / "critic" / "tiny-2x4.safetensors").string());

    // The plan flown (as `talon simulate` flies its 100 Hz file): its outcome and its log, whole
    // and the rows around the start of the trajectory (the settle phase's last, the first few).
    const planner::TrajectoryFile file =
        fuzz::seedTrajectory(pipeline, (out / "plan-100hz.json").string());
    std::filesystem::remove(out / "plan-100hz.json");
    const sim::Simulator simulator(pipeline.robot(), pipeline.scene(),
                                   sim::loadSimSettings(sim::defaultSimPath()));
    std::vector<sim::LogRow> log;
    sim::RunOptions logging;
    logging.log = &log;
    const sim::Outcome outcome = simulator.run(file.reference, 3, logging);
    writeText(out / "outcome_json" / "outcome.json",
              sim::outcomeJson(outcome, "plan.json", 3,
                               planner::trajectoryChecksum(file.condition, file.z))
                      .dump(2) +
                  "\n");
    writeText(out / "rollout_csv" / "whole.csv", sim::logCsv(log));
    std::vector<sim::LogRow> piece;
    for (const sim::LogRow& r : log)
      if (r.t > -0.05 && r.t < 0.1) piece.push_back(r);
    writeText(out / "rollout_csv" / "piece.csv", sim::logCsv(piece));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_make_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
