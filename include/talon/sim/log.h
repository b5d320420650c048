/// @file
/// The rollout log: one row per reference sample. Its fields are listed once (TALON_LOG_FIELDS)
/// and the struct, the CSV writer and reader (report.h) and the Python properties are generated
/// from the list.
#pragma once

#include <Eigen/Geometry>

#include <cmath>

#include "talon/core/types.h"

namespace talon::sim {

// X(type, member, name, columns, decimals, doc): `name` is the Python property, `columns` the
// CSV header cells (a Mat3 is written as its unit quaternion w, x, y, z), `decimals` the CSV
// precision (ignored for int).
#define TALON_LOG_FIELDS(X)                                                                   \
  X(double, t, "t", "t", 3, "trajectory time [s] (negative during the settle phase)")         \
  X(Vec3, p_ref_W, "p_ref", "p_ref_x,p_ref_y,p_ref_z", 6, "platform reference (world) [m]")   \
  X(Vec3, p_W, "p", "p_x,p_y,p_z", 6, "platform position (world) [m]")                        \
  X(Vec3, ee_ref_W, "ee_ref", "ee_ref_x,ee_ref_y,ee_ref_z", 6,                                \
    "end-effector reference (world) [m]")                                                     \
  X(Vec3, ee_W, "ee", "ee_x,ee_y,ee_z", 6, "end-effector position (world) [m]")               \
  X(Vec3, object_W, "object", "object_x,object_y,object_z", 6, "object position (world) [m]") \
  X(Vec3, joints, "joints", "joint0,joint1,joint2", 6, "servo angles [rad]")                  \
  X(double, tilt_deg, "tilt_deg", "tilt_deg", 4, "platform tilt [deg]")                       \
  X(double, thrust_n, "thrust_n", "thrust_n", 4, "collective thrust [N]")                     \
  X(double, gripper, "gripper", "gripper_m", 5, "finger closure [m] (0 = open)")              \
  X(int, finger_contacts, "finger_contacts", "finger_contacts", 0,                            \
    "fingers touching the object (0..2)")                                                     \
  X(Mat3, R_WB, "quaternion", "qw,qx,qy,qz", 7, "platform attitude (body to world)")

/// How a log field's type is stored as numbers (CSV cells, Python array columns).
template <class T>
struct LogValue;
template <>
struct LogValue<double> {
  static constexpr int kCount = 1;
  static double initial() { return 0.0; }
  static void put(double v, double* out) { out[0] = v; }
  static bool get(const double* in, double* v) {
    *v = in[0];
    return true;
  }
};
template <>
struct LogValue<int> {
  static constexpr int kCount = 1;
  static int initial() { return 0; }
  static void put(int v, double* out) { out[0] = v; }
  static bool get(const double* in, int* v) {
    *v = static_cast<int>(in[0]);
    return in[0] == *v;  // an integer, and within int's range (|cells| <= 1e6)
  }
};
template <>
struct LogValue<Vec3> {
  static constexpr int kCount = 3;
  static Vec3 initial() { return Vec3::Zero(); }
  static void put(const Vec3& v, double* out) {
    for (int k = 0; k < 3; ++k)
      out[k] = v[k];
  }
  static bool get(const double* in, Vec3* v) {
    *v = Vec3(in[0], in[1], in[2]);
    return true;
  }
};
template <>
struct LogValue<Mat3> {
  static constexpr int kCount = 4;
  static Mat3 initial() { return Mat3::Identity(); }
  static void put(const Mat3& R, double* out) {
    const Eigen::Quaterniond q(R);
    out[0] = q.w(), out[1] = q.x(), out[2] = q.y(), out[3] = q.z();
  }
  /// False unless the four numbers are a unit quaternion (within 1e-4).
  static bool get(const double* in, Mat3* R) {
    const Eigen::Quaterniond q(in[0], in[1], in[2], in[3]);
    if (!(std::abs(q.norm() - 1.0) <= 1e-4)) return false;
    *R = q.normalized().toRotationMatrix();
    return true;
  }
};

/// One logged instant (at the reference rate).
struct LogRow {
#define TALON_LOG_MEMBER(type, member, name, columns, decimals, doc) \
  type member = LogValue<type>::initial();
  TALON_LOG_FIELDS(TALON_LOG_MEMBER)
#undef TALON_LOG_MEMBER
};

/// The numbers in a row (the CSV's columns).
constexpr int kLogColumns = 0
#define TALON_LOG_COUNT(type, member, name, columns, decimals, doc) +LogValue<type>::kCount
    TALON_LOG_FIELDS(TALON_LOG_COUNT)
#undef TALON_LOG_COUNT
    ;

}  // namespace talon::sim
