#include "talon/sim/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/parse.h"

namespace talon::sim {

nlohmann::ordered_json outcomeJson(const Outcome& o, const std::string& trajectory,
                                   std::uint64_t seed) {
  return {{"trajectory", trajectory},
          {"seed", seed},
          {"contact", o.contact},
          {"lift", o.lift},
          {"complete", o.complete},
          {"failure", failureName(o.failure)},
          {"detail", o.detail},
          {"scene",
           {{"object_mass_kg", o.scene.object_mass_kg},
            {"friction", o.scene.friction},
            {"offset_m", {o.scene.offset_m.x(), o.scene.offset_m.y()}}}},
          {"metrics",
           {{"touch_time_s", o.touch_time_s},
            {"ee_offset_at_touch_m", o.ee_offset_at_touch_m},
            {"tracking_rms_m", o.tracking_rms_m},
            {"tracking_max_m", o.tracking_max_m},
            {"ee_tracking_max_m", o.ee_tracking_max_m},
            {"peak_thrust_n", o.peak_thrust_n},
            {"object_lift_max_m", o.object_lift_max_m},
            {"simulated_s", o.simulated_s}}}};
}

std::string outcomeLine(const Outcome& o) {
  return fmt::format(
      "contact {} lift {} complete {}  failure {}{}  (mass {:.3f} kg, friction {:.2f}, touch "
      "offset {:.1f} mm, tracking rms {:.1f} mm)",
      o.contact, o.lift, o.complete, failureName(o.failure),
      o.detail.empty() ? "" : " (" + o.detail + ")", o.scene.object_mass_kg, o.scene.friction,
      1e3 * o.ee_offset_at_touch_m, 1e3 * o.tracking_rms_m);
}

nlohmann::json readOutcomeFile(const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(readFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not JSON (" + e.what() + ")");
  }
  const auto typed = [&](const char* key, bool boolean) {
    return j.contains(key) && (boolean ? j[key].is_boolean() : j[key].is_string());
  };
  if (!j.is_object() || !typed("complete", true) || !typed("contact", true) ||
      !typed("lift", true) || !typed("failure", false) ||
      (j.contains("detail") && !typed("detail", false)))
    throw InputError(path + ": not an outcome file (talon simulate --out writes one)");
  return j;
}

const char* const kLogCsvHeader =
    "t,p_ref_x,p_ref_y,p_ref_z,p_x,p_y,p_z,ee_ref_x,ee_ref_y,ee_ref_z,ee_x,ee_y,ee_z,object_x,"
    "object_y,object_z,joint0,joint1,joint2,tilt_deg,thrust_n,gripper_m,finger_contacts,qw,qx,qy,"
    "qz";

std::string logCsv(const std::vector<LogRow>& log) {
  std::ostringstream s;
  s << kLogCsvHeader << "\n";
  for (const auto& r : log) {
    const Eigen::Quaterniond q(r.R_WB);
    s << fmt::format(
        "{:.3f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f}"
        ","
        "{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.4f},{:.4f},{:.5f},{},{:.7f},{:.7f},{:.7f},"
        "{:.7f}\n",
        r.t, r.p_ref.x(), r.p_ref.y(), r.p_ref.z(), r.p.x(), r.p.y(), r.p.z(), r.ee_ref_W.x(),
        r.ee_ref_W.y(), r.ee_ref_W.z(), r.ee_W.x(), r.ee_W.y(), r.ee_W.z(), r.object_W.x(),
        r.object_W.y(), r.object_W.z(), r.joints.x(), r.joints.y(), r.joints.z(), r.tilt_deg,
        r.thrust_n, r.gripper, r.finger_contacts, q.w(), q.x(), q.y(), q.z());
  }
  return s.str();
}

std::vector<LogRow> readLogCsv(const std::string& path) {
  constexpr int kColumns = 27;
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
      if (line != kLogCsvHeader)
        refuse("not a rollout log of this version (talon simulate --log writes one); header: " +
               line.substr(0, 80));
      continue;
    }
    if (line.empty()) continue;
    if (log.size() >= kMaxLogRows)
      refuse(fmt::format("more than {} rows: longer than any rollout", kMaxLogRows));
    double v[kColumns];
    int n = 0;
    std::size_t start = 0;
    while (start <= line.size()) {
      const std::size_t comma = std::min(line.find(',', start), line.size());
      if (n == kColumns) refuse(fmt::format("more than {} columns", kColumns));
      const std::string cell = line.substr(start, comma - start);
      if (!isDecimalNumber(cell))
        refuse(fmt::format("column {} is not a decimal number: '{}'", n + 1, cell.substr(0, 40)));
      v[n] = std::strtod(cell.c_str(), nullptr);
      if (!std::isfinite(v[n])) refuse(fmt::format("column {} is not finite", n + 1));
      ++n;
      start = comma + 1;
    }
    if (n != kColumns) refuse(fmt::format("{} columns, expected {}", n, kColumns));
    for (int k = 0; k < kColumns; ++k)
      if (std::abs(v[k]) > 1e6) refuse(fmt::format("column {} is out of range: {}", k + 1, v[k]));
    LogRow r;
    r.t = v[0];
    r.p_ref = Vec3(v[1], v[2], v[3]);
    r.p = Vec3(v[4], v[5], v[6]);
    r.ee_ref_W = Vec3(v[7], v[8], v[9]);
    r.ee_W = Vec3(v[10], v[11], v[12]);
    r.object_W = Vec3(v[13], v[14], v[15]);
    r.joints = Vec3(v[16], v[17], v[18]);
    r.tilt_deg = v[19];
    r.thrust_n = v[20];
    r.gripper = v[21];
    if (v[22] != 0.0 && v[22] != 1.0 && v[22] != 2.0) refuse("finger_contacts must be 0, 1 or 2");
    r.finger_contacts = static_cast<int>(v[22]);
    const Eigen::Quaterniond q(v[23], v[24], v[25], v[26]);
    if (std::abs(q.norm() - 1.0) > 1e-4) refuse("the attitude quaternion is not a unit quaternion");
    r.R_WB = q.normalized().toRotationMatrix();
    if (!log.empty() && !(r.t > log.back().t)) refuse("times must increase");
    log.push_back(r);
  }
  if (number == 0) throw InputError(path + ": empty file");
  if (log.size() < 2) throw InputError(path + ": fewer than 2 rows");
  return log;
}

}  // namespace talon::sim
