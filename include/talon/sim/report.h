/// @file
/// Output formats of a rollout: the outcome as JSON and the per-step log as CSV (read by
/// tools/plot_rollout.py and the viewer).
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "talon/sim/simulator.h"

namespace talon::sim {

/// The outcome of flying @p trajectory (a file name, for the record) with @p seed;
/// @p trajectory_checksum identifies what was flown (planner::trajectoryChecksum of its
/// condition and z), so that an outcome is never shown beside another trajectory.
nlohmann::ordered_json outcomeJson(const Outcome& outcome, const std::string& trajectory,
                                   std::uint64_t seed, const std::string& trajectory_checksum);

/// One line for people: the labels, the failure and the scene draw ("contact true lift ...").
std::string outcomeLine(const Outcome& outcome);

/// Why the labels of one outcome contradict each other ("" when they do not): the simulator's
/// rule (Simulator::fly) gives lift only with contact, complete only with lift, failure "none"
/// exactly when complete, "dropped" when lifted but not complete, "not_lifted" with contact but
/// no lift, "no_contact", "pushed_object" and "not_flown" without contact.
std::string outcomeContradiction(bool contact, bool lift, bool complete, Failure failure);

/// Reads an outcome file (`talon simulate --out`): a JSON object whose contact, lift and
/// complete are booleans, failure a failure name consistent with them (outcomeContradiction),
/// detail (when present) a string and trajectory_checksum a string. Throws InputError naming
/// @p path otherwise.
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
