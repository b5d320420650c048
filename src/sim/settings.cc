#include "talon/sim/settings.h"

#include "talon/core/config.h"
#include "talon/core/error.h"

namespace talon::sim {

void SimSettings::validate(const std::string& source) const {
  const FieldCheck c(source);
  c.inRange("timestep_s", timestep_s, 1e-4, 0.01);
  c.require(solver_iterations >= 1, "solver_iterations", "must be >= 1");
  c.positive("solver_tolerance", solver_tolerance);
  c.inRange("reference_rate_hz", reference_rate_hz, 1.0, 1000.0);
  c.nonNegative("settle_s", settle_s);
  c.nonNegative("hover_after_s", hover_after_s);
  const FieldCheck g = c.nested("gains");
  for (int k = 0; k < 3; ++k) {
    g.nonNegative("position", gains.position[k]);
    g.nonNegative("velocity", gains.velocity[k]);
    g.nonNegative("integral", gains.integral[k]);
    g.nonNegative("attitude", gains.attitude[k]);
    g.nonNegative("rate", gains.rate[k]);
  }
  g.nonNegative("integral_limit_m_s", gains.integral_limit_m_s);
  c.positive("servo_kp_nm_rad", servo_kp_nm_rad);
  c.nonNegative("servo_kd_nm_s_rad", servo_kd_nm_s_rad);
  c.nonNegative("gripper_lead_s", gripper_lead_s);
  c.positive("gripper_force_n", gripper_force_n);
  c.positive("gripper_open_m", gripper_open_m);
  c.positive("finger_half_height_m", finger_half_height_m);
  c.positive("object_mass_min_kg", object_mass_min_kg);
  c.require(object_mass_max_kg >= object_mass_min_kg, "object_mass_max_kg",
            "must be >= object_mass_min_kg");
  c.positive("friction_min", friction_min);
  c.require(friction_max >= friction_min, "friction_max", "must be >= friction_min");
  c.nonNegative("placement_offset_m", placement_offset_m);
  c.nonNegative("contact_window_before_s", contact_window_before_s);
  c.nonNegative("contact_window_after_s", contact_window_after_s);
  c.positive("lift_height_m", lift_height_m);
  c.inRange("crash_tilt_deg", crash_tilt_deg, 10.0, 180.0);
}

SimSettings loadSimSettings(const std::string& path) {
  YamlReader r = YamlReader::fromFile(path);
  SimSettings s;
  r.read("timestep_s", s.timestep_s);
  r.read("solver_iterations", s.solver_iterations);
  r.read("solver_tolerance", s.solver_tolerance);
  r.read("reference_rate_hz", s.reference_rate_hz);
  r.read("settle_s", s.settle_s);
  r.read("hover_after_s", s.hover_after_s);
  YamlReader g = r.child("gains");
  g.read("position", s.gains.position);
  g.read("velocity", s.gains.velocity);
  g.read("integral", s.gains.integral);
  g.read("integral_limit_m_s", s.gains.integral_limit_m_s);
  g.read("attitude", s.gains.attitude);
  g.read("rate", s.gains.rate);
  g.finish();
  r.read("servo_kp_nm_rad", s.servo_kp_nm_rad);
  r.read("servo_kd_nm_s_rad", s.servo_kd_nm_s_rad);
  r.read("gripper_lead_s", s.gripper_lead_s);
  r.read("gripper_force_n", s.gripper_force_n);
  r.read("gripper_open_m", s.gripper_open_m);
  r.read("finger_half_height_m", s.finger_half_height_m);
  r.read("object_mass_min_kg", s.object_mass_min_kg);
  r.read("object_mass_max_kg", s.object_mass_max_kg);
  r.read("friction_min", s.friction_min);
  r.read("friction_max", s.friction_max);
  r.read("placement_offset_m", s.placement_offset_m);
  r.read("contact_window_before_s", s.contact_window_before_s);
  r.read("contact_window_after_s", s.contact_window_after_s);
  r.read("lift_height_m", s.lift_height_m);
  r.read("crash_tilt_deg", s.crash_tilt_deg);
  r.finish();
  s.validate(path);
  return s;
}

std::string defaultSimPath() {
  return std::string(TALON_SOURCE_DIR) + "/config/sim.yaml";
}

}  // namespace talon::sim
