/// @file
/// Output formats of a rollout: the outcome as JSON and the per-step log as CSV (read by
/// tools/plot_rollout.py and the viewer).
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "talon/sim/simulator.h"

namespace talon::sim {

/// The outcome of flying @p trajectory (a file name, for the record) with @p seed.
nlohmann::ordered_json outcomeJson(const Outcome& outcome, const std::string& trajectory,
                                   std::uint64_t seed);

/// One line for people: the labels, the failure and the scene draw ("contact true lift ...").
std::string outcomeLine(const Outcome& outcome);

/// Reads an outcome file (`talon simulate --out`): a JSON object whose contact, lift and
/// complete are booleans and failure (and detail, when present) strings. Throws InputError
/// naming @p path otherwise.
nlohmann::json readOutcomeFile(const std::string& path);

/// The log as CSV, one row per logged instant, with a header line (logCsvHeader).
std::string logCsv(const std::vector<LogRow>& log);
/// The header line of logCsv (without the newline): the columns of TALON_LOG_FIELDS.
const std::string& logCsvHeader();
/// Reads a log written by logCsv (`talon simulate --log`): the header must be this build's, every
/// row complete and finite, times increasing, the attitude a unit quaternion. Throws InputError
/// naming @p path and the line.
std::vector<LogRow> readLogCsv(const std::string& path);

}  // namespace talon::sim
