/// @file
/// Geometric primitives of a scene with signed distance and its gradient (world frame, metres):
/// axis-aligned boxes, vertical cylinders and spheres. The signed distance is negative inside.
/// Gradients are unit vectors (the outward normal of the nearest surface point) except on the
/// medial axis, where one of the equally near faces is chosen.
#pragma once

#include <string>

#include "talon/core/enum_names.h"
#include "talon/core/types.h"

namespace talon::scene {

/// The kind of a primitive.
enum class Shape { kBox, kCylinder, kSphere };

/// One primitive. For a box, `half_extents_m` are the half sizes along x, y, z; for a vertical
/// cylinder, x is the radius and z the half height; for a sphere, x is the radius.
struct Primitive {
  Shape shape = Shape::kBox;                  ///< kind of primitive
  Vec3 center_W_m = Vec3::Zero();             ///< centre in the world frame [m]
  Vec3 half_extents_m = Vec3::Constant(0.1);  ///< half sizes, see above [m], > 0
  std::string name;                           ///< for messages and plots

  /// An axis-aligned box of full size @p size_m centred at @p center_W_m.
  static Primitive box(const Vec3& center_W_m, const Vec3& size_m, std::string name = "");
  /// A vertical cylinder.
  static Primitive cylinder(const Vec3& center_W_m, double radius_m, double height_m,
                            std::string name = "");
  /// A sphere.
  static Primitive sphere(const Vec3& center_W_m, double radius_m, std::string name = "");

  /// Signed distance of @p p_W [m]; @p gradient (may be null) receives d/dp.
  double signedDistance(const Vec3& p_W, Vec3* gradient = nullptr) const;
  /// Highest z of the primitive [m].
  double topZ() const {
    return center_W_m.z() + (shape == Shape::kSphere ? half_extents_m.x() : half_extents_m.z());
  }
};

}  // namespace talon::scene

template <>
struct talon::EnumNames<talon::scene::Shape> {
  static constexpr const char* names[] = {"box", "cylinder", "sphere"};
};
