#include "talon/scene/task.h"

#include <cmath>

namespace talon::scene {

TALON_DEFINE_SCHEMA(GateSpec, TALON_GATE_FIELDS)
TALON_DEFINE_SCHEMA(BasketSpec, TALON_BASKET_FIELDS)
TALON_DEFINE_SCHEMA(PlaceSpec, TALON_PLACE_FIELDS)
namespace {
void checkMotion(const FieldCheck& c, const MotionSpec& m) {
  c.less("change_after_min_s", m.change_after_min_s, "change_after_max_s", m.change_after_max_s);
}
}  // namespace
TALON_DEFINE_SCHEMA_WITH_RELATIONS(MotionSpec, TALON_MOTION_FIELDS, checkMotion)

std::vector<std::string> taskConditionNames(TaskKind task) {
  switch (task) {
    case TaskKind::kGrasp:
      return {};
    case TaskKind::kGate:
      return {"gate.roll_rad", "gate.pitch_rad"};
    case TaskKind::kThrow:
      return {"basket.x_m", "basket.y_m"};
    case TaskKind::kPlace:
      return {};
    case TaskKind::kMoving:
      return {"object.vx_m_s", "object.vy_m_s"};
  }
  return {};
}

std::array<const char*, kTaskEvents> taskEventNames(TaskKind task) {
  switch (task) {
    case TaskKind::kGrasp:
    case TaskKind::kMoving:
      return {"contact", "lift", "complete"};
    case TaskKind::kGate:
      return {"crossed", "clear", "complete"};
    case TaskKind::kThrow:
      return {"release", "entry", "retention"};
    case TaskKind::kPlace:
      return {"release", "placed", "complete"};
  }
  return {"", "", ""};
}

const char* keyTimeName(TaskKind task) {
  switch (task) {
    case TaskKind::kGrasp:
    case TaskKind::kMoving:
      return "grasp";
    case TaskKind::kGate:
      return "crossing";
    case TaskKind::kThrow:
    case TaskKind::kPlace:
      return "release";
  }
  return "";
}

double OrientedBox::signedDistance(const Vec3& p_W, Vec3* gradient) const {
  const Vec3 q = R_W.transpose() * (p_W - center_W_m);
  const Vec3 d = q.cwiseAbs() - half_m;
  const Vec3 outside = d.cwiseMax(0.0);
  const double out = outside.norm();
  if (out > 0.0) {
    if (gradient != nullptr) {
      Vec3 g_local;
      for (int k = 0; k < 3; ++k)
        g_local[k] = (q[k] >= 0.0 ? 1.0 : -1.0) * outside[k] / out;
      *gradient = R_W * g_local;
    }
    return out;
  }
  int axis = 0;
  d.maxCoeff(&axis);
  if (gradient != nullptr) *gradient = R_W.col(axis) * (q[axis] >= 0.0 ? 1.0 : -1.0);
  return d[axis];
}

BasketPose basketPose(const BasketSpec& spec, double dx_m, double dy_m) {
  BasketPose b;
  b.center_W_m = spec.center_W_m + Vec3(dx_m, dy_m, 0.0);
  const double t = spec.wall_m, h = spec.wall_height_m, in = 0.5 * spec.inner_m;
  b.inner_half_m = in;
  b.floor_z_m = b.center_W_m.z() + t;
  b.rim_z_m = b.floor_z_m + h;
  const double out = in + t;  // outer half width
  b.walls[0] = {b.center_W_m + Vec3(0.0, 0.0, 0.5 * t), Mat3::Identity(), Vec3(out, out, 0.5 * t)};
  const double zc = b.floor_z_m + 0.5 * h;
  const Vec3 wall_x(0.5 * t, out, 0.5 * h), wall_y(in, 0.5 * t, 0.5 * h);
  const double c = in + 0.5 * t;
  b.walls[1] = {Vec3(b.center_W_m.x() + c, b.center_W_m.y(), zc), Mat3::Identity(), wall_x};
  b.walls[2] = {Vec3(b.center_W_m.x() - c, b.center_W_m.y(), zc), Mat3::Identity(), wall_x};
  b.walls[3] = {Vec3(b.center_W_m.x(), b.center_W_m.y() + c, zc), Mat3::Identity(), wall_y};
  b.walls[4] = {Vec3(b.center_W_m.x(), b.center_W_m.y() - c, zc), Mat3::Identity(), wall_y};
  return b;
}

Mat3 gateRotation(double roll_rad, double pitch_rad) {
  return (Eigen::AngleAxisd(pitch_rad, Vec3::UnitY()) * Eigen::AngleAxisd(roll_rad, Vec3::UnitX()))
      .toRotationMatrix();
}

GatePose gatePose(const GateSpec& spec, double roll_rad, double pitch_rad) {
  GatePose g;
  g.center_W_m = spec.center_W_m;
  g.R_WG = gateRotation(roll_rad, pitch_rad);
  const double w = 0.5 * spec.opening_width_m, h = 0.5 * spec.opening_height_m;
  const double b = spec.bar_width_m, d = 0.5 * spec.bar_depth_m;
  // Top and bottom bars span the corners; the side bars fill the opening's height.
  const Vec3 centers_G[4] = {Vec3(0.0, 0.0, h + 0.5 * b), Vec3(0.0, 0.0, -h - 0.5 * b),
                             Vec3(0.0, w + 0.5 * b, 0.0), Vec3(0.0, -w - 0.5 * b, 0.0)};
  const Vec3 halves[4] = {Vec3(d, w + b, 0.5 * b), Vec3(d, w + b, 0.5 * b), Vec3(d, 0.5 * b, h),
                          Vec3(d, 0.5 * b, h)};
  for (int i = 0; i < 4; ++i)
    g.bars[i] = {spec.center_W_m + g.R_WG * centers_G[i], g.R_WG, halves[i]};
  return g;
}

}  // namespace talon::scene
