#include "talon/scene/primitives.h"

#include <algorithm>
#include <cmath>

namespace talon::scene {

Primitive Primitive::box(const Vec3& center_W_m, const Vec3& size_m, std::string name) {
  return {Shape::kBox, center_W_m, 0.5 * size_m, std::move(name)};
}

Primitive Primitive::cylinder(const Vec3& center_W_m, double radius_m, double height_m,
                              std::string name) {
  return {Shape::kCylinder, center_W_m, Vec3(radius_m, radius_m, 0.5 * height_m), std::move(name)};
}

Primitive Primitive::sphere(const Vec3& center_W_m, double radius_m, std::string name) {
  return {Shape::kSphere, center_W_m, Vec3::Constant(radius_m), std::move(name)};
}

namespace {
/// Signed distance of a point to a box with half extents h centred at the origin, in any
/// dimension (used for 3-D boxes and for the (radial, z) box of a cylinder).
template <int N>
double boxDistance(const Eigen::Matrix<double, N, 1>& d, const Eigen::Matrix<double, N, 1>& h,
                   Eigen::Matrix<double, N, 1>* grad) {
  const Eigen::Matrix<double, N, 1> q = d.cwiseAbs() - h;
  const Eigen::Matrix<double, N, 1> outside = q.cwiseMax(0.0);
  const double outside_norm = outside.norm();
  if (outside_norm > 0.0) {
    if (grad != nullptr)
      for (int k = 0; k < N; ++k)
        (*grad)[k] = (d[k] >= 0.0 ? 1.0 : -1.0) * outside[k] / outside_norm;
    return outside_norm;
  }
  int axis = 0;
  const double inside = q.maxCoeff(&axis);
  if (grad != nullptr) {
    grad->setZero();
    (*grad)[axis] = d[axis] >= 0.0 ? 1.0 : -1.0;
  }
  return inside;
}
}  // namespace

double Primitive::signedDistance(const Vec3& p_W, Vec3* gradient) const {
  const Vec3 d = p_W - center_W_m;
  switch (shape) {
    case Shape::kBox:
      return boxDistance<3>(d, half_extents_m, gradient);
    case Shape::kSphere: {
      const double r = d.norm();
      if (gradient != nullptr) *gradient = r > 0.0 ? Vec3(d / r) : Vec3(Vec3::UnitZ());
      return r - half_extents_m.x();
    }
    case Shape::kCylinder: {
      const double radial = std::hypot(d.x(), d.y());
      const Vec2 rz(radial, d.z());
      Vec2 g2;
      const double dist = boxDistance<2>(rz, Vec2(half_extents_m.x(), half_extents_m.z()),
                                         gradient != nullptr ? &g2 : nullptr);
      if (gradient != nullptr) {
        const Vec2 dir = radial > 0.0 ? Vec2(d.x() / radial, d.y() / radial) : Vec2(1.0, 0.0);
        *gradient = Vec3(g2.x() * dir.x(), g2.x() * dir.y(), g2.y());
      }
      return dist;
    }
  }
  return 0.0;
}

}  // namespace talon::scene
