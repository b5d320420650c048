/// @file
/// The moving-object evaluation (`talon eval moving`, issue 25): N conditions of the moving
/// scene flown at each object speed (0, 0.1, 0.2, 0.3, 0.5 m/s; the heading is the condition's),
/// with and without the cart's mid-approach change, by (a) one plan at the start (open loop)
/// and (b) receding-horizon replanning. Condition k and its simulator seed (seed + k) are the
/// same for every speed, change and method (paired). Success is the grasp's complete event; the
/// document has the 95 % Wilson intervals, the failures, the replanning latency p50 / p99 and
/// the late, failed and fallback replans.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "talon/deploy/replanner.h"

namespace talon::experiments {

/// The speeds of the evaluation [m/s].
inline const std::vector<double> kMovingSpeeds = {0.0, 0.1, 0.2, 0.3, 0.5};

/// One flight of the evaluation, as summarized.
struct MovingRun {
  double speed_m_s = 0.0;
  bool change = false, replan = false;
  int condition = 0;
  bool complete = false;
  std::string failure;
  double offset_m = -1.0;  ///< end effector from the object at touch [m]
  int plans = 0, switched = 0, late = 0, failed = 0, fallback = 0;  ///< replans (first excluded)
  int first_failed = 0;  ///< first-plan attempts that failed (retried at the next observation)
  std::vector<double> replan_ms;  ///< every replan's latency (the first plan excluded)
  double first_ms = 0.0;          ///< the first plan's [ms]
  double jump_p = 0.0, jump_v = 0.0, jump_a = 0.0;  ///< the largest jumps at the switches
};

/// All flights.
struct MovingEval {
  std::uint64_t seed = 0;
  int conditions = 0;
  std::vector<double> speeds;
  double deadline_s = 0.0;      ///< the replans' deadline
  std::vector<MovingRun> runs;  ///< speed-major, then change, method, condition
};

/// Flies the evaluation on @p threads threads; @p progress receives (done, total).
MovingEval evalMoving(const deploy::Session& session, int conditions, std::uint64_t seed,
                      const std::vector<double>& speeds, int threads,
                      std::function<void(int, int)> progress = {});

/// The document (format talon-eval-moving): per speed, change and method the success with its
/// interval and the failures; the replanning latency and counts; every run.
nlohmann::ordered_json movingEvalJson(const MovingEval& e);
/// The table for people (and RESULTS.md).
std::string movingEvalMarkdown(const MovingEval& e);

}  // namespace talon::experiments
