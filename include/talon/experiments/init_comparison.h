/// @file
/// `talon eval init`: the same fresh conditions planned from each named initializer
/// (heuristic, Offline prior, Online prior), with the planner's statistics per method.
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "talon/deploy/session.h"
#include "talon/planner/batch.h"

namespace talon::experiments {

/// `talon eval init`: the same fresh conditions planned from each named initializer.
struct InitComparison {
  scene::TaskKind task = scene::TaskKind::kGrasp;  ///< the session's task (its event names)
  std::vector<std::string> methods;                ///< in order
  std::vector<planner::PlanSummary> summaries;     ///< one per method
  /// Closed-loop outcomes per method and condition (empty when not flown); the randomization
  /// seed of condition k is k for every method, so the scenes are paired.
  std::vector<std::vector<sim::Outcome>> outcomes;
};
/// The initializers of `talon eval init` by name: "heuristic", "offline" (the prior at
/// @p offline_path), "online" (at @p online_path); throws InputError for another name.
std::vector<std::pair<std::string, std::unique_ptr<planner::Initializer>>> namedInitializers(
    const planner::Pipeline& pipeline, const std::vector<std::string>& names,
    const std::string& offline_path, const std::string& online_path);
/// Non-owning (name, initializer) pairs of @p owned, in order.
std::vector<std::pair<std::string, const planner::Initializer*>> initializerViews(
    const std::vector<std::pair<std::string, std::unique_ptr<planner::Initializer>>>& owned);

/// Runs the comparison. @p initializers pairs names with initializers; with @p fly every plan
/// is flown (simulator seed = condition index).
InitComparison compareInitializers(
    const deploy::Session& session,
    const std::vector<std::pair<std::string, const planner::Initializer*>>& initializers,
    std::uint64_t seed, int n, int threads,
    const std::function<void(const std::string&, int, int)>& progress = {}, bool fly = false);
/// The comparison as JSON (with per-run objectives and iterations for the figure).
nlohmann::ordered_json comparisonJson(const InitComparison& comparison, std::uint64_t seed,
                                      double tau_J);
/// The comparison as a Markdown table.
std::string comparisonMarkdown(const InitComparison& comparison);

}  // namespace talon::experiments
