// Rollout logs (`talon simulate --log`, CSV): talon::sim::readLogCsv, then the check of
// `talon view --rollout` that the log is a rollout of its trajectory (view::rolloutMismatch),
// against the seed plan (support/seed_plan.h) that the seed logs were flown on. What is read
// must keep the reader's promises: finite values, increasing times, unit attitudes, 0..2
// finger contacts.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "seed_plan.h"
#include "talon/core/error.h"
#include "talon/sim/report.h"
#include "talon/view/viewer.h"

namespace {
const talon::traj::SampledTrajectory* reference = nullptr;
const talon::planner::Pipeline* pipeline = nullptr;
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  static const talon::planner::Pipeline loaded = talon::planner::Pipeline::load();
  pipeline = &loaded;
  static const talon::planner::TrajectoryFile file =
      talon::fuzz::seedTrajectory(loaded, talon::fuzz::inputFolder() + "/seed-trajectory.json");
  reference = &file.reference;
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = talon::fuzz::writeInput(data, size, "log.csv");
  try {
    const std::vector<talon::sim::LogRow> log = talon::sim::readLogCsv(path);
    for (std::size_t i = 0; i < log.size(); ++i) {
      const talon::sim::LogRow& r = log[i];
      talon::fuzz::require(std::isfinite(r.t) && r.p_W.allFinite() && r.p_ref_W.allFinite() &&
                               r.ee_W.allFinite() && r.object_W.allFinite() &&
                               r.joints.allFinite() && std::isfinite(r.thrust_n),
                           "log row with a non-finite value");
      talon::fuzz::require(i == 0 || r.t > log[i - 1].t, "log times not increasing");
      talon::fuzz::require(r.finger_contacts >= 0 && r.finger_contacts <= 2,
                           "log row with finger contacts outside 0..2");
      talon::fuzz::require(std::abs(r.R_WB.determinant() - 1.0) < 1e-6,
                           "log row whose attitude is not a rotation");
    }
    (void)talon::view::rolloutMismatch(*reference, pipeline->robot(), pipeline->scene(), log);
  } catch (const talon::InputError&) {
  }
  return 0;
}
