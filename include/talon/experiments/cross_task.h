/// @file
/// The paper's cross-task table (Discussion, "Cross-task numerical comparison"): the Tilted
/// Gate's cost and iterations and the Throw's success and iterations per method, composed from
/// the three studies that measure them (`eval init --task gate --fly`, `eval init --task throw
/// --fly`, `eval select --task throw`), beside the paper's numbers, with which orderings hold.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <string>

#include "talon/experiments/evaluation.h"

namespace talon::experiments {

/// One row of the paper's cross-task table; NaN where the paper has "-".
struct PaperCrossTaskRow {
  const char* method;            ///< "heuristic", "offline", "online" or "eac"
  double gate_cost_1e4;          ///< Tilted Gate cost, x1e4 (the paper's scale, not our J)
  double gate_iterations;        ///< Tilted Gate optimizer iterations
  double throw_success_percent;  ///< Throw success (retention) [%]
  double throw_iterations;       ///< Throw optimizer iterations
};
/// The paper's table, in its row order: Heuristic, Offline, Online, EAC.
const std::array<PaperCrossTaskRow, 4>& paperCrossTask();
/// The paper's row of @p method (as above), nullptr for another name.
const PaperCrossTaskRow* paperCrossTaskRow(const std::string& method);

/// The cross-task table from the JSON records of the three studies: @p gate_init (eval init,
/// task gate, methods heuristic, offline and online; flown or not), @p throw_init (eval init,
/// task throw, the same methods, flown) and @p throw_select (eval select, task throw). Per
/// method our numbers with their 95 % intervals beside the paper's, and each of the paper's
/// orderings with whether it holds here (paired intervals that exclude 0). Throws InputError
/// when a record is not the study it is named as (another task, a method missing, not flown).
nlohmann::ordered_json crossTaskJson(const nlohmann::json& gate_init,
                                     const nlohmann::json& throw_init,
                                     const nlohmann::json& throw_select);
/// The same as a Markdown table and a list of the orderings.
std::string crossTaskMarkdown(const nlohmann::ordered_json& cross_task);

/// The three records' files.
struct CrossTaskFiles {
  std::string gate_init;     ///< eval init --task gate (--fly for its flown success)
  std::string throw_init;    ///< eval init --task throw --fly
  std::string throw_select;  ///< eval select --task throw
};
/// `talon experiment cross-task` and `talon reproduce`: reads @p files and composes the table
/// (JSON, Markdown and the figure's plotter, tools/plot_cross_task.py). Throws InputError for
/// a file that is unreadable, not JSON or not its study's record.
Evaluation evalCrossTask(const CrossTaskFiles& files);

}  // namespace talon::experiments
