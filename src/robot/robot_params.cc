#include "talon/robot/robot_params.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "talon/core/config.h"
#include "talon/core/error.h"
#include "talon/core/paths.h"

namespace talon::robot {

namespace {
void checkRotors(const FieldCheck& c, const RotorParams& s) {
  c.less("thrust_min_n", s.thrust_min_n, "thrust_max_n", s.thrust_max_n);
}
void checkDelta(const FieldCheck& c, const DeltaArmParams& s) {
  c.less("joint_min_deg", s.joint_min_rad, "joint_max_deg", s.joint_max_rad);
  c.require(s.home_D_m.z() < 0.0, "home_D_m", "the end effector must be below the base (z < 0)");
  c.require(s.grasp_extension_m < 0.0, "grasp_extension_m", "must be < 0 (below the base)");
}
void checkGripper(const FieldCheck& c, const GripperParams& s) {
  c.require(s.open_m > s.pad_half_thickness_m, "open_m", "must be > pad_half_thickness_m");
}
void checkLimits(const FieldCheck& c, const PlanningLimits& s) {
  c.less("thrust_acc_min_m_s2", s.thrust_acc_min_m_s2, "thrust_acc_max_m_s2",
         s.thrust_acc_max_m_s2);
}
// The rotors must lift the robot, and the planner's thrust bound must be one they can give.
void checkRobot(const FieldCheck& c, const RobotParams& s) {
  const double full_thrust_acc = 4.0 * s.rotors.thrust_max_n / s.platform.mass_kg;
  c.require(full_thrust_acc > s.platform.gravity_m_s2, "rotors.thrust_max_n",
            fmt::format("four rotors of {} N cannot lift {} kg (need > {:.3g} N each)",
                        s.rotors.thrust_max_n, s.platform.mass_kg,
                        s.platform.mass_kg * s.platform.gravity_m_s2 / 4.0));
  c.require(s.limits.thrust_acc_max_m_s2 <= full_thrust_acc, "limits.thrust_acc_max_m_s2",
            fmt::format("must be <= 4 thrust_max_n / mass_kg = {:.3g} m/s^2 (got {})",
                        full_thrust_acc, s.limits.thrust_acc_max_m_s2));
  c.require(-s.gripper.pad_top_below_plate_m - s.delta.tool_z_m > -s.delta.fingertip_below_grasp_m,
            "gripper.pad_top_below_plate_m", "the pad top must be above the fingertip");
}
}  // namespace

TALON_DEFINE_SCHEMA(PlatformParams, TALON_PLATFORM_FIELDS)
TALON_DEFINE_SCHEMA_WITH_RELATIONS(RotorParams, TALON_ROTOR_FIELDS, checkRotors)
TALON_DEFINE_SCHEMA_WITH_RELATIONS(DeltaArmParams, TALON_DELTA_FIELDS, checkDelta)
TALON_DEFINE_SCHEMA_WITH_RELATIONS(GripperParams, TALON_GRIPPER_FIELDS, checkGripper)
TALON_DEFINE_SCHEMA_WITH_RELATIONS(PlanningLimits, TALON_LIMIT_FIELDS, checkLimits)
TALON_DEFINE_SCHEMA_WITH_RELATIONS(RobotParams, TALON_ROBOT_FIELDS, checkRobot)

void RobotParams::validate(const std::string& source) const {
  schema().validate(*this, source);
}

std::vector<Vec3> padCorners(const RobotParams& r) {
  const GripperParams& g = r.gripper;
  const double bottom = -r.delta.fingertip_below_grasp_m;
  const double top = -g.pad_top_below_plate_m - r.delta.tool_z_m;  // plate frame -> grasp point
  std::vector<Vec3> corners;
  for (const double side : {1.0, -1.0})
    for (const double y : {g.open_m - g.pad_half_thickness_m, g.open_m + g.pad_half_thickness_m})
      for (const double x : {-g.pad_half_length_m, g.pad_half_length_m})
        for (const double z : {bottom, top})
          corners.emplace_back(x, side * y, z);
  return corners;
}

std::vector<CollisionSphere> platformSpheres(const RobotParams& r) {
  std::vector<CollisionSphere> s;
  const double grid = kBodyHalfWidthM - kBodyHalfHeightM;  // inner grid: the box's outline
  for (const double x : {-grid, 0.0, grid})
    for (const double y : {-grid, 0.0, grid})
      s.push_back({Vec3(x, y, 0.0), kBodyHalfHeightM});
  constexpr double kRing = 0.02;  // ring sphere radius; the ring reaches the disc's rim
  const double l = r.rotors.arm_length_m;
  for (int i = 0; i < 4; ++i) {
    const double a = deg2rad(45.0 + 90.0 * i);
    const Vec3 dir(std::cos(a), std::sin(a), 0.0);
    const Vec3 rotor = l * dir;
    // The boom between the body box and the rotor disc.
    s.push_back({0.5 * (kBodyHalfWidthM * std::sqrt(2.0) + l - kRotorRadiusM) * dir, 0.015});
    s.push_back({rotor, kRing});
    for (int k = 0; k < 6; ++k) {
      const double b = deg2rad(60.0 * k);
      s.push_back({rotor + (kRotorRadiusM - kRing) * Vec3(std::cos(b), std::sin(b), 0.0), kRing});
    }
  }
  return s;
}

std::vector<CollisionSphere> effectorSpheres(const RobotParams& r) {
  const GripperParams& g = r.gripper;
  const double bottom = -r.delta.fingertip_below_grasp_m;
  const double top = -g.pad_top_below_plate_m - r.delta.tool_z_m;  // pad top above the grasp point
  const double plate = -r.delta.tool_z_m;  // the plate above the grasp point
  constexpr double kPad = 0.02;
  std::vector<CollisionSphere> s;
  for (const double side : {1.0, -1.0}) {
    // Two spheres per pad from the fingertip to the pad top, and the finger bar's end.
    s.push_back({Vec3(0.0, side * g.open_m, bottom + kPad), kPad});
    s.push_back({Vec3(0.0, side * g.open_m, std::max(top - kPad, bottom + kPad)), kPad});
    s.push_back({Vec3(0.0, side * (g.open_m - kPad), plate), kPad});
  }
  s.push_back({Vec3(0.0, 0.0, plate), r.delta.effector_radius_m + 0.01});
  return s;
}

double foldedProfileMidZ(const RobotParams& r) {
  double top = -1e9, bottom = 1e9;
  for (const CollisionSphere& s : platformSpheres(r))
    top = std::max(top, s.center_m.z() + s.radius_m);
  const Vec3 ee_B = r.platform.p_B_D_m + r.delta.home_D_m;
  for (const CollisionSphere& s : effectorSpheres(r))
    bottom = std::min(bottom, ee_B.z() + s.center_m.z() - s.radius_m);
  return 0.5 * (top + bottom);
}

RobotParams loadRobotParams(const std::string& path) {
  return RobotParams::schema().load(path);
}

std::string defaultRobotPath() {
  return dataPath("config/robot.yaml");
}

}  // namespace talon::robot
