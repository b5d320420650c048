/// @file
/// The planner's benchmarks as whole-flow measurements (`talon bench plan|deploy`; the
/// simulator's is rolloutThroughputJson in execution.h): one thread, one condition after the
/// other, so the times are those a single planner sees.
#pragma once

#include <nlohmann/json.hpp>

#include <functional>

#include "talon/deploy/session.h"

namespace talon::experiments {

/// Plans conditions 0 .. @p conditions - 1 of @p seed from @p init: pass and usable rates,
/// their agreement, objective, iterations and stage times; with @p runs, every plan too.
nlohmann::ordered_json benchPlanJson(const deploy::Session& session, const deploy::InitSpec& init,
                                     int conditions, std::uint64_t seed, bool runs,
                                     const std::function<void(int, int)>& progress = {});
/// The deployed planner on the same conditions: time per plan and stage (median, p90, max),
/// mean calls and the acceptance rate.
nlohmann::ordered_json benchDeployJson(const deploy::Session& session, int conditions,
                                       std::uint64_t seed,
                                       const std::function<void(int, int)>& progress = {});

/// Receding-horizon replanning on one thread (issue 25): @p flights moving flights (conditions
/// 0 .. flights - 1 of @p seed at @p speed_m_s, with the mid-approach change when @p change),
/// replanned at the deploy settings' rate; the latency of every replan (wall time from the
/// observation to the spliced reference; median, p90, p99, max), the first plans', the
/// iterations, the late, failed and fallback replans and the flights completed.
nlohmann::ordered_json benchReplanJson(const deploy::Session& session, int flights,
                                       std::uint64_t seed, double speed_m_s, bool change,
                                       const std::function<void(int, int)>& progress = {});

}  // namespace talon::experiments
