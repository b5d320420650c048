/// @file
/// The planning budget study (`talon eval budget`): pass rate, usable rate and median J of
/// each initializer against the optimizer's per-call iteration cap tau_iter.
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

#include "talon/deploy/session.h"

namespace talon::experiments {

/// The caps of the table: 5, 10, 20, 40, 60, 80, 120, 400.
std::vector<int> defaultBudgetCaps();

/// Plans conditions 0 .. @p n - 1 of @p seed with each of @p methods (heuristic, offline, online;
/// see namedInitializers) under each cap in @p caps (lbfgs.max_iterations; >= 1), @p threads
/// workers. @p progress (may be empty) gets (done, total) over caps x methods x conditions.
nlohmann::ordered_json runBudget(const deploy::Session& session, const std::vector<int>& caps,
                                 const std::vector<std::string>& methods,
                                 const std::string& offline_prior, std::uint64_t seed, int n,
                                 int threads, const std::function<void(int, int)>& progress = {});
/// The table: one row per cap, pass / usable / median J per method.
std::string budgetMarkdown(const nlohmann::ordered_json& j);

}  // namespace talon::experiments
