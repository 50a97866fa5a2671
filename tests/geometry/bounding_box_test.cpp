#include "geometry/bounding_box.hpp"
#include "geometry/tessellation.hpp"
#include "tests/geometry/test_util.hpp"

namespace hurdle::geometry {
namespace {

using Eigen::Vector3d;

TEST(BoundingBox, AxisAlignedIsExact) {
  const std::vector<Ssv> s = {Ssv::line({0, 0, 0.07}, {0, 0.35, 0.07}, 0.1)};
  const AxisAlignedBox box = axis_aligned_box(s);
  EXPECT_LE((box.min - Vector3d(-0.1, -0.1, -0.03)).norm(), 1e-15);
  EXPECT_LE((box.max - Vector3d(0.1, 0.45, 0.17)).norm(), 1e-15);
  EXPECT_THROW(axis_aligned_box(std::vector<Ssv>{}), std::invalid_argument);
  EXPECT_THROW(gravity_aligned_box(std::vector<Ssv>{}), std::invalid_argument);
}

TEST(BoundingBox, GravityAlignedRecoversYawOfARotatedCapsule) {
  for (double yaw : {0.0, 0.3, -0.6, 1.2, 2.0}) {
    const Vector3d d(std::cos(yaw), std::sin(yaw), 0);
    const std::vector<Ssv> s = {
        Ssv::line(Vector3d(1, 2, 0.5) - 0.4 * d, Vector3d(1, 2, 0.5) + 0.4 * d, 0.05)};
    const GravityAlignedBox box = gravity_aligned_box(s);
    // The long side follows the capsule, whichever of the box's axes carries it.
    const Vector3d sorted_xy = Vector3d(std::max(box.size.x(), box.size.y()),
                                        std::min(box.size.x(), box.size.y()), box.size.z());
    EXPECT_LE((sorted_xy - Vector3d(0.9, 0.1, 0.1)).norm(), 1e-9) << "yaw " << yaw;
    EXPECT_LE((box.center - Vector3d(1, 2, 0.5)).norm(), 1e-9);
    EXPECT_GT(box.yaw, -M_PI / 4 - 1e-12);
    EXPECT_LE(box.yaw, M_PI / 4 + 1e-12);
    EXPECT_NEAR(box.bottom(), 0.45, 1e-12);
    EXPECT_NEAR(box.top(), 0.55, 1e-12);
  }
}

// Boxes enclose the SSVs' surfaces (tessellation vertices lie on them), and the gravity-aligned
// footprint is never larger than the axis-aligned one.
TEST(BoundingBox, EncloseRandomSetsAndAreTight) {
  test::Random rnd(8);
  for (int k = 0; k < 300; ++k) {
    std::vector<Ssv> set;
    const int n = rnd.integer(1, 4);
    const Vector3d c = rnd.in_ball(5.0);
    for (int i = 0; i < n; ++i) {
      set.push_back(test::random_ssv(rnd, static_cast<SsvType>(rnd.integer(0, 2)), c, 0.5)
                        .with_radius(rnd.uniform(0.001, 0.2)));
    }
    const AxisAlignedBox aabb = axis_aligned_box(set);
    const GravityAlignedBox gab = gravity_aligned_box(set);
    Vector3d lo = Vector3d::Constant(1e9), hi = -lo;
    for (const Ssv& s : set) {
      const SsvMesh m = tessellate(s, 1e-3);
      for (const Vector3d& v : m.mesh.vertices) {
        ASSERT_TRUE(gab.contains(v, 1e-9));
        ASSERT_TRUE((v.array() >= aabb.min.array() - 1e-9).all() &&
                    (v.array() <= aabb.max.array() + 1e-9).all());
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
    }
    // Tight: the surface reaches every face of the AABB to within the tessellation deviation.
    EXPECT_LE((lo - aabb.min).cwiseAbs().maxCoeff(), 1e-3 + 1e-9);
    EXPECT_LE((hi - aabb.max).cwiseAbs().maxCoeff(), 1e-3 + 1e-9);
    EXPECT_LE(gab.size.x() * gab.size.y(), aabb.size().x() * aabb.size().y() * (1 + 1e-12));
  }
}

}  // namespace
}  // namespace hurdle::geometry
