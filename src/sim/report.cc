#include "talon/sim/report.h"

#include <fmt/format.h>

#include <sstream>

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

std::string logCsv(const std::vector<LogRow>& log) {
  std::ostringstream s;
  s << "t,p_ref_x,p_ref_y,p_ref_z,p_x,p_y,p_z,ee_ref_x,ee_ref_y,ee_ref_z,ee_x,ee_y,ee_z,object_x,"
       "object_y,object_z,"
       "joint0,joint1,joint2,tilt_deg,thrust_n,gripper_m,finger_contacts\n";
  for (const auto& r : log)
    s << fmt::format(
        "{:.3f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f}"
        ","
        "{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.4f},{:.4f},{:.5f},{}\n",
        r.t, r.p_ref.x(), r.p_ref.y(), r.p_ref.z(), r.p.x(), r.p.y(), r.p.z(), r.ee_ref_W.x(),
        r.ee_ref_W.y(), r.ee_ref_W.z(), r.ee_W.x(), r.ee_W.y(), r.ee_W.z(), r.object_W.x(),
        r.object_W.y(), r.object_W.z(), r.joints.x(), r.joints.y(), r.joints.z(), r.tilt_deg,
        r.thrust_n, r.gripper, r.finger_contacts);
  return s.str();
}

}  // namespace talon::sim
