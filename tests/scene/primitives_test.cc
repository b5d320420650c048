#include "talon/scene/primitives.h"

#include <gtest/gtest.h>

#include "finite_difference.h"
#include "talon/core/rng.h"

namespace talon::scene {
namespace {

TEST(Primitives, KnownDistances) {
  const Primitive box = Primitive::box(Vec3(0, 0, 0.5), Vec3(1.0, 2.0, 1.0));
  EXPECT_NEAR(box.signedDistance(Vec3(0, 0, 2.0)), 1.0, 1e-12);  // above the top face
  EXPECT_NEAR(box.signedDistance(Vec3(0.5 + 0.3, 1.0 + 0.4, 0.5)), 0.5, 1e-12);  // off an edge
  EXPECT_NEAR(box.signedDistance(Vec3(0, 0, 0.5)), -0.5, 1e-12);  // centre: nearest face x
  EXPECT_NEAR(box.topZ(), 1.0, 1e-12);
  const Primitive cyl = Primitive::cylinder(Vec3(1, 1, 1), 0.2, 2.0);
  EXPECT_NEAR(cyl.signedDistance(Vec3(1.5, 1, 1)), 0.3, 1e-12);
  EXPECT_NEAR(cyl.signedDistance(Vec3(1, 1, 2.5)), 0.5, 1e-12);
  EXPECT_NEAR(cyl.signedDistance(Vec3(1.05, 1, 1)), -0.15, 1e-12);
  const Primitive sphere = Primitive::sphere(Vec3(0, 0, 0), 0.5);
  EXPECT_NEAR(sphere.signedDistance(Vec3(0, 3, 4)), 4.5, 1e-12);
}

TEST(Primitives, GradientsMatchFiniteDifferences) {
  Rng rng(5);
  const Primitive prims[] = {Primitive::box(Vec3(0.1, -0.2, 0.3), Vec3(0.6, 0.4, 0.8)),
                             Primitive::cylinder(Vec3(0, 0, 1), 0.3, 1.2),
                             Primitive::sphere(Vec3(0.5, 0.5, 0.5), 0.25)};
  for (const Primitive& prim : prims) {
    for (int i = 0; i < 200; ++i) {
      const Vec3 p =
          prim.center_W_m + Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
      Vec3 g;
      prim.signedDistance(p, &g);
      const VecX fd = test::numericGradient(
          [&](const VecX& x) { return prim.signedDistance(Vec3(x)); }, p, 1e-7);
      // Skip the medial axis and edges, where the distance is not differentiable.
      if (std::abs(fd.norm() - 1.0) > 1e-6) continue;
      EXPECT_LE((g - fd).norm(), 1e-6) << enumName(prim.shape) << " at " << p.transpose();
      EXPECT_NEAR(g.norm(), 1.0, 1e-12);
    }
  }
}

}  // namespace
}  // namespace talon::scene
