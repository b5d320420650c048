#include "talon/sim/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <sstream>
#include <type_traits>

#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/json_error.h"
#include "talon/core/parse.h"

namespace talon::sim {

nlohmann::ordered_json outcomeJson(const Outcome& o, const std::string& trajectory,
                                   std::uint64_t seed, const std::string& trajectory_checksum) {
  nlohmann::ordered_json j = {{"trajectory", trajectory},
                              {"trajectory_checksum", trajectory_checksum},
                              {"seed", seed},
                              {"task", enumName(o.task)}};
  const auto names = scene::taskEventNames(o.task);
  for (int e = 0; e < scene::kTaskEvents; ++e)
    j[names[e]] = o.events[e];
  j["failure"] = failureName(o.failure);
  j["detail"] = o.detail;
  if (scene::picksUp(o.task))
    j["scene"] = {{"perception", enumName(o.scene.perception)},
                  {"object_mass_kg", o.scene.object_mass_kg},
                  {"friction", o.scene.friction},
                  {"offset_m", {o.scene.offset_m.x(), o.scene.offset_m.y()}}};
  const char* event_time = scene::picksUp(o.task)             ? "touch_time_s"
                           : o.task == scene::TaskKind::kGate ? "crossing_time_s"
                                                              : "separation_time_s";
  j["metrics"] = {{event_time, o.touch_time_s},         {"tracking_rms_m", o.tracking_rms_m},
                  {"tracking_max_m", o.tracking_max_m}, {"ee_tracking_max_m", o.ee_tracking_max_m},
                  {"peak_thrust_n", o.peak_thrust_n},   {"simulated_s", o.simulated_s}};
  if (scene::picksUp(o.task)) {
    j["metrics"]["ee_offset_at_touch_m"] = o.ee_offset_at_touch_m;
    j["metrics"]["object_lift_max_m"] = o.object_lift_max_m;
  } else if (o.task == scene::TaskKind::kGate) {
    j["metrics"]["gate_clearance_m"] = o.gate_clearance_m;
  } else if (o.task == scene::TaskKind::kThrow) {
    j["metrics"]["ball_above_rim_max_m"] = o.object_lift_max_m;
  } else if (o.task == scene::TaskKind::kPlace) {
    j["metrics"]["place_offset_m"] = o.place_offset_m;
  }
  return j;
}

std::string eventsText(const Outcome& o) {
  const auto names = scene::taskEventNames(o.task);
  std::string text;
  for (int e = 0; e < scene::kTaskEvents; ++e)
    text += fmt::format("{}{} {}", e == 0 ? "" : " ", names[e], o.events[e]);
  return text;
}

std::string outcomeLine(const Outcome& o) {
  const std::string failure = fmt::format("{}  failure {}{}", eventsText(o), failureName(o.failure),
                                          o.detail.empty() ? "" : " (" + o.detail + ")");
  if (o.task == scene::TaskKind::kGate)
    return fmt::format("{}  (closest to a bar {:.1f} mm, tracking rms {:.1f} mm)", failure,
                       1e3 * o.gate_clearance_m, 1e3 * o.tracking_rms_m);
  if (o.task == scene::TaskKind::kThrow)
    return fmt::format("{}  (tracking rms {:.1f} mm)", failure, 1e3 * o.tracking_rms_m);
  if (o.task == scene::TaskKind::kPlace)
    return fmt::format(
        "{}  (mass {:.3f} kg, friction {:.2f}, {}, tracking rms {:.1f} mm)", failure,
        o.scene.object_mass_kg, o.scene.friction,
        o.place_offset_m < 0.0
            ? std::string("placement not judged")
            : fmt::format("came to rest {:.1f} mm from its target", 1e3 * o.place_offset_m),
        1e3 * o.tracking_rms_m);
  return fmt::format(
      "{}  (mass {:.3f} kg, friction {:.2f}, touch offset {:.1f} mm, tracking rms "
      "{:.1f} mm)",
      failure, o.scene.object_mass_kg, o.scene.friction, 1e3 * o.ee_offset_at_touch_m,
      1e3 * o.tracking_rms_m);
}

nlohmann::json readOutcomeFile(const std::string& path) {
  nlohmann::json j;
  try {
    j = parseJson(readFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not JSON (" + jsonError(e) + ")");
  }
  const auto typed = [&](const char* key, bool boolean) {
    return j.contains(key) && (boolean ? j[key].is_boolean() : j[key].is_string());
  };
  const char* not_outcome = ": not an outcome file (talon simulate --out writes one)";
  if (!j.is_object() || !typed("failure", false) ||
      (j.contains("detail") && !typed("detail", false)))
    throw InputError(path + not_outcome);
  if (!typed("trajectory_checksum", false) || !typed("task", false))
    throw InputError(path +
                     ": no trajectory_checksum or task (written by an older Talon? "
                     "simulate it again)");
  const std::optional<scene::TaskKind> task =
      findEnum<scene::TaskKind>(j["task"].get<std::string>());
  if (!task) throw InputError(path + ": its task is not a task name");
  std::array<bool, scene::kTaskEvents> events{};
  const auto names = scene::taskEventNames(*task);
  for (int e = 0; e < scene::kTaskEvents; ++e) {
    if (!typed(names[e], true)) throw InputError(path + not_outcome);
    events[e] = j[names[e]].get<bool>();
  }
  const std::optional<Failure> failure = findEnum<Failure>(j["failure"].get<std::string>());
  if (!failure) throw InputError(path + ": its failure is not a failure name");
  const std::string contradiction = outcomeContradiction(*task, events, *failure);
  if (!contradiction.empty()) throw InputError(path + ": its labels contradict: " + contradiction);
  return j;
}

namespace {
// Whether @p failure can name a rollout of @p task.
bool failureOfTask(scene::TaskKind task, Failure failure) {
  switch (failure) {
    case Failure::kNoContact:
    case Failure::kPushedObject:
    case Failure::kNotLifted:
    case Failure::kDropped:
    case Failure::kPressedIntoTable:
      return scene::picksUp(task);
    case Failure::kMissedGate:
    case Failure::kHitGate:
      return task == scene::TaskKind::kGate;
    case Failure::kNotReleased:
      return task == scene::TaskKind::kThrow || task == scene::TaskKind::kPlace;
    case Failure::kMissedBasket:
    case Failure::kBouncedOut:
      return task == scene::TaskKind::kThrow;
    case Failure::kMisplaced:
      return task == scene::TaskKind::kPlace;
    default:
      return true;
  }
}
}  // namespace

std::string outcomeContradiction(scene::TaskKind task,
                                 const std::array<bool, scene::kTaskEvents>& events,
                                 Failure failure) {
  const auto names = scene::taskEventNames(task);
  for (int e = 1; e < scene::kTaskEvents; ++e)
    if (events[e] && !events[e - 1]) return fmt::format("{} without {}", names[e], names[e - 1]);
  const bool complete = events.back();
  if (complete != (failure == Failure::kNone))
    return fmt::format("{} {} with failure {}", names.back(), complete, failureName(failure));
  if (!failureOfTask(task, failure))
    return fmt::format("failure {} in the {} task", failureName(failure), enumName(task));
  if (failure == Failure::kNotFlown && events[0])
    return fmt::format("failure not_flown with {}", names[0]);
  if (scene::picksUp(task)) {
    const bool contact = events[kContactEvent], lift = events[kLiftEvent];
    if (failure == Failure::kDropped && !lift) return "failure dropped without lift";
    if (failure == Failure::kNotLifted && (!contact || lift))
      return "failure not_lifted needs contact and no lift";
    if ((failure == Failure::kNoContact || failure == Failure::kPushedObject) && contact)
      return fmt::format("failure {} with contact", failureName(failure));
  } else if (task == scene::TaskKind::kGate) {
    if (failure == Failure::kMissedGate && events[kCrossedEvent])
      return "failure missed_gate with crossed";
    if (failure == Failure::kHitGate && events[kClearEvent]) return "failure hit_gate with clear";
  } else if (task == scene::TaskKind::kThrow) {
    if (failure == Failure::kNotReleased && events[kReleaseEvent])
      return "failure not_released with release";
    if (failure == Failure::kMissedBasket && (!events[kReleaseEvent] || events[kEntryEvent]))
      return "failure missed_basket needs release and no entry";
    if (failure == Failure::kBouncedOut && !events[kEntryEvent])
      return "failure bounced_out without entry";
  } else if (task == scene::TaskKind::kPlace) {
    if (failure == Failure::kNotReleased && events[kReleaseEvent])
      return "failure not_released with release";
    if (failure == Failure::kMisplaced && (!events[kReleaseEvent] || events[kPlacedEvent]))
      return "failure misplaced needs release and not placed";
  }
  return "";
}

namespace {
// The CSV header: every field's columns, in the order of TALON_LOG_FIELDS.
std::string logHeader() {
  std::string h;
#define TALON_LOG_HEADER(type, member, name, columns, decimals, doc) \
  h += (h.empty() ? "" : ",") + std::string(columns);
  TALON_LOG_FIELDS(TALON_LOG_HEADER)
#undef TALON_LOG_HEADER
  return h;
}

void appendCells(std::string* line, const double* v, int count, int decimals, bool integer) {
  for (int k = 0; k < count; ++k) {
    if (!line->empty()) *line += ',';
    *line += integer ? fmt::format("{}", static_cast<int>(v[k]))
                     : fmt::format("{:.{}f}", v[k], decimals);
  }
}
}  // namespace

const std::string& logCsvHeader() {
  static const std::string header = logHeader();
  return header;
}

std::string logCsv(const std::vector<LogRow>& log) {
  std::string out = logCsvHeader() + "\n";
  for (const LogRow& r : log) {
    std::string line;
#define TALON_LOG_WRITE(type, member, name, columns, decimals, doc)                     \
  {                                                                                     \
    double v[LogValue<type>::kCount];                                                   \
    LogValue<type>::put(r.member, v);                                                   \
    appendCells(&line, v, LogValue<type>::kCount, decimals, std::is_same_v<type, int>); \
  }
    TALON_LOG_FIELDS(TALON_LOG_WRITE)
#undef TALON_LOG_WRITE
    out += line + "\n";
  }
  return out;
}

std::vector<LogRow> readLogCsv(const std::string& path) {
  // 2,000 s at 100 Hz: beyond any rollout (max_reference_s plus the settle and hold phases).
  constexpr std::size_t kMaxLogRows = 200000;
  const std::string text = readFile(path);
  std::vector<LogRow> log;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  const auto refuse = [&](const std::string& why) {
    throw InputError(fmt::format("{}:{}: {}", path, number, why));
  };
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (number == 1) {
      // What the line holds is not quoted: the file may be anything (a user's secrets given
      // by mistake).
      if (line != logCsvHeader())
        refuse(
            fmt::format("not a rollout log of this version (talon simulate --log writes one): "
                        "its first line is not the header of {} columns t,p_ref_x,...",
                        kLogColumns));
      continue;
    }
    if (line.empty()) continue;
    if (log.size() >= kMaxLogRows)
      refuse(fmt::format("more than {} rows: longer than any rollout", kMaxLogRows));
    double v[kLogColumns];
    int n = 0;
    std::size_t start = 0;
    while (start <= line.size()) {
      const std::size_t comma = std::min(line.find(',', start), line.size());
      if (n == kLogColumns) refuse(fmt::format("more than {} columns", kLogColumns));
      const std::string cell = line.substr(start, comma - start);
      if (!isDecimalNumber(cell))
        refuse(fmt::format("column {} is not a decimal number: '{}'", n + 1, cell.substr(0, 40)));
      v[n] = std::strtod(cell.c_str(), nullptr);
      if (!std::isfinite(v[n])) refuse(fmt::format("column {} is not finite", n + 1));
      ++n;
      start = comma + 1;
    }
    if (n != kLogColumns) refuse(fmt::format("{} columns, expected {}", n, kLogColumns));
    for (int k = 0; k < kLogColumns; ++k)
      if (std::abs(v[k]) > 1e6) refuse(fmt::format("column {} is out of range: {}", k + 1, v[k]));
    LogRow r;
    int at = 0;
#define TALON_LOG_READ(type, member, name, columns, decimals, doc)                   \
  if (!LogValue<type>::get(v + at, &r.member))                                       \
    refuse(fmt::format("{} ({}) is not a valid {}", columns, name,                   \
                       std::is_same_v<type, Mat3> ? "unit quaternion" : "integer")); \
  at += LogValue<type>::kCount;
    TALON_LOG_FIELDS(TALON_LOG_READ)
#undef TALON_LOG_READ
    if (r.finger_contacts < 0 || r.finger_contacts > 2) refuse("finger_contacts must be 0, 1 or 2");
    if (!log.empty() && !(r.t > log.back().t)) refuse("times must increase");
    log.push_back(r);
  }
  if (number == 0) throw InputError(path + ": empty file");
  if (log.size() < 2) throw InputError(path + ": fewer than 2 rows");
  return log;
}

}  // namespace talon::sim
