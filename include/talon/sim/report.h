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

/// One line for people: the events, the failure and the scene draw ("contact true lift ...").
std::string outcomeLine(const Outcome& outcome);
/// The events alone ("contact true lift true complete false").
std::string eventsText(const Outcome& outcome);

/// Why the events of one outcome of @p task contradict each other ("" when they do not): each
/// event needs the one before it; failure "none" exactly when the last (complete) holds; the
/// failure is one of the task's or any task's (simulator.h); not_flown without any event; for
/// the grasp, "dropped" when lifted but not complete, "not_lifted" with contact but no lift,
/// "no_contact" and "pushed_object" without contact; for the gate, "missed_gate" without
/// crossed, "hit_gate" without clear.
std::string outcomeContradiction(scene::TaskKind task,
                                 const std::array<bool, scene::kTaskEvents>& events,
                                 Failure failure);

/// Reads an outcome file (`talon simulate --out`): a JSON object with its task, whose events
/// (scene::taskEventNames) are booleans, failure a failure name consistent with them
/// (outcomeContradiction), detail (when present) a string and trajectory_checksum a string.
/// Throws InputError naming @p path otherwise.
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
