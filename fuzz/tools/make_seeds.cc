// Writes seed inputs for the harnesses with Talon's own writers, so the seeds always have the
// current file formats (and whatever checksums they carry): small trajectory priors and
// safetensors files, small HDF5 datasets and trajectory files of a real plan at 10 Hz and
// 2 Hz. Usage: fuzz_make_seeds OUTDIR (writes OUTDIR/<harness>/...). Run by scripts/fuzz.sh.
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "talon/core/rng.h"
#include "talon/learn/dataset.h"
#include "talon/learn/mlp.h"
#include "talon/learn/normalization.h"
#include "talon/learn/prior.h"
#include "talon/learn/safetensors.h"
#include "talon/planner/pipeline.h"
#include "talon/planner/trajectory_file.h"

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

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUTDIR\n", argv[0]);
    return 2;
  }
  const std::filesystem::path out = argv[1];
  try {
    for (const char* h : {"prior", "safetensors", "dataset_h5", "trajectory_json"})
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
    const scene::Condition c = scene::Condition::fromVector(Vec6(-1.5, 0.2, 0.5, 1.5, -0.3, 0.4));
    const planner::PlanResult plan = pipeline.plan(c, *pipeline.heuristic());
    if (!plan.planned()) throw std::runtime_error("the seed plan failed: " + plan.init.message);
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
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_make_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
