#include "talon/opt/settings.h"

#include "talon/core/config.h"
#include "talon/core/error.h"

namespace talon::opt {

void OptimizerSettings::validate(const std::string& source) const {
  const FieldCheck c(source);
  c.require(pieces >= 2 && pieces <= 32, "pieces", "must be in [2, 32]");
  c.require(grasp_waypoint >= 1 && grasp_waypoint <= pieces - 1, "grasp_waypoint",
            "must be in [1, pieces - 1]");
  c.require(samples_per_piece >= 2 && samples_per_piece <= 256, "samples_per_piece",
            "must be in [2, 256]");
  c.nonNegative("energy_weight", energy_weight);
  c.nonNegative("time_weight", time_weight);
  c.positive("hinge_smoothing", hinge_smoothing);
  const FieldCheck w = c.nested("weights");
  w.nonNegative("speed", weights.speed);
  w.nonNegative("thrust", weights.thrust);
  w.nonNegative("tilt", weights.tilt);
  w.nonNegative("body_rate", weights.body_rate);
  w.nonNegative("arm_feasibility", weights.arm_feasibility);
  w.nonNegative("servo_rate", weights.servo_rate);
  w.nonNegative("platform_collision", weights.platform_collision);
  w.nonNegative("arm_collision", weights.arm_collision);
  w.nonNegative("ground", weights.ground);
  w.nonNegative("ee_penetration", weights.ee_penetration);
  c.nonNegative("grasp_position_weight", grasp_position_weight);
  c.nonNegative("grasp_velocity_weight", grasp_velocity_weight);
  c.nonNegative("grasp_orientation_weight", grasp_orientation_weight);
  c.nonNegative("arm_collision_radius_m", arm_collision_radius_m);
  c.nonNegative("finger_clearance_m", finger_clearance_m);
  c.nonNegative("object_tolerance_m", object_tolerance_m);
  c.positive("duration_scale_s", duration_scale_s);
  const FieldCheck l = c.nested("lbfgs");
  l.require(lbfgs.memory >= 3 && lbfgs.memory <= 64, "memory", "must be in [3, 64]");
  l.require(lbfgs.max_iterations >= 1, "max_iterations", "must be >= 1");
  l.positive("g_epsilon", lbfgs.g_epsilon);
  l.require(lbfgs.past >= 0, "past", "must be >= 0");
  l.nonNegative("delta", lbfgs.delta);
  l.require(lbfgs.max_linesearch >= 1, "max_linesearch", "must be >= 1");
  c.positive("tau_J", tau_J);
  c.require(tau_iter >= 1, "tau_iter", "must be >= 1");
}

void readOptimizerSettings(YamlReader& r, OptimizerSettings& s) {
  r.read("pieces", s.pieces);
  r.read("grasp_waypoint", s.grasp_waypoint);
  r.read("samples_per_piece", s.samples_per_piece);
  r.read("energy_weight", s.energy_weight);
  r.read("time_weight", s.time_weight);
  r.read("hinge_smoothing", s.hinge_smoothing);
  YamlReader w = r.child("weights");
  w.read("speed", s.weights.speed);
  w.read("thrust", s.weights.thrust);
  w.read("tilt", s.weights.tilt);
  w.read("body_rate", s.weights.body_rate);
  w.read("arm_feasibility", s.weights.arm_feasibility);
  w.read("servo_rate", s.weights.servo_rate);
  w.read("platform_collision", s.weights.platform_collision);
  w.read("arm_collision", s.weights.arm_collision);
  w.read("ground", s.weights.ground);
  w.read("ee_penetration", s.weights.ee_penetration);
  w.finish();
  r.read("grasp_position_weight", s.grasp_position_weight);
  r.read("grasp_velocity_weight", s.grasp_velocity_weight);
  r.read("grasp_orientation_weight", s.grasp_orientation_weight);
  int level = static_cast<int>(s.objective);
  r.read("objective_level", level);
  if (level < 0 || level > 3)
    throw ConfigError(r.where("objective_level") + ": must be 0, 1, 2 or 3");
  s.objective = static_cast<ObjectiveLevel>(level);
  r.read("arm_collision_radius_m", s.arm_collision_radius_m);
  r.read("finger_clearance_m", s.finger_clearance_m);
  r.read("object_tolerance_m", s.object_tolerance_m);
  r.read("duration_scale_s", s.duration_scale_s);
  YamlReader l = r.child("lbfgs");
  l.read("memory", s.lbfgs.memory);
  l.read("max_iterations", s.lbfgs.max_iterations);
  l.read("g_epsilon", s.lbfgs.g_epsilon);
  l.read("past", s.lbfgs.past);
  l.read("delta", s.lbfgs.delta);
  l.read("max_linesearch", s.lbfgs.max_linesearch);
  l.finish();
  r.markUsed("heuristic");  // read by talon::init
  YamlReader cal = r.child("calibration");
  cal.read("tau_J", s.tau_J);
  cal.read("tau_iter", s.tau_iter);
  cal.markUsed("method");
  cal.markUsed("command");
  cal.markUsed("agreement");
  cal.markUsed("date");
  cal.finish();
}

OptimizerSettings loadOptimizerSettings(const std::string& path) {
  YamlReader reader = YamlReader::fromFile(path);
  OptimizerSettings s;
  readOptimizerSettings(reader, s);
  reader.finish();
  s.validate(path);
  return s;
}

std::string defaultOptimizerPath() {
  return std::string(TALON_SOURCE_DIR) + "/config/optimizer.yaml";
}

}  // namespace talon::opt
