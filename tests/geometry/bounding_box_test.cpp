#include <cmath>
#include <random>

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

// Gift wrapping (Jarvis 1973) as the brute-force reference: from the lowest-x point, each next
// vertex is the point every other lies left of (the farthest among collinear ones).
std::vector<Eigen::Vector2d> jarvis_hull(const std::vector<Eigen::Vector2d>& p) {
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::size_t start = 0;
  for (std::size_t i = 1; i < p.size(); ++i) {
    if (p[i].x() < p[start].x() || (p[i].x() == p[start].x() && p[i].y() < p[start].y())) {
      start = i;
    }
  }
  std::vector<Eigen::Vector2d> hull;
  std::size_t cur = start;
  do {
    hull.push_back(p[cur]);
    std::size_t next = cur == 0 ? 1 : 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p[i] == p[cur]) continue;
      const double c = cross(p[cur], p[next], p[i]);
      if (c < 0.0 || (c == 0.0 && (p[i] - p[cur]).norm() > (p[next] - p[cur]).norm())) next = i;
    }
    cur = next;
  } while (p[cur] != p[start] && hull.size() <= p.size());
  return hull;
}

// The hull with the octagon's interior dropped first is the brute force's, vertex for vertex,
// on clouds the fits meet: blobs, thin bands (a wall's footprint), rings (few interior points),
// grids with repeated and collinear points, and sets below the filter's 64 points.
TEST(BoundingBox, ConvexHullMatchesGiftWrapping) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 60; ++k) {
    const int n = 5 + static_cast<int>(u(rng) * 3000);
    std::vector<Eigen::Vector2d> p;
    for (int i = 0; i < n; ++i) {
      const double a = u(rng), b = u(rng);
      switch (k % 4) {
        case 0:
          p.emplace_back(a, 0.6 * b);
          break;
        case 1:
          p.emplace_back(a, 0.01 * b);
          break;
        case 2:
          p.emplace_back(std::cos(6.3 * a) * (0.99 + 0.01 * b),
                         std::sin(6.3 * a) * (0.99 + 0.01 * b));
          break;
        default:
          p.emplace_back(std::floor(a * 8) / 8, std::floor(b * 5) / 5);
          break;
      }
    }
    const double turn = u(rng) * 3.0;
    const Eigen::Rotation2Dd R(turn);
    for (auto& q : p) q = R * q + Eigen::Vector2d(2.0, -1.0);
    const std::vector<Eigen::Vector2d> fast = convex_hull_2d(p), slow = jarvis_hull(p);
    ASSERT_EQ(fast.size(), slow.size()) << "case " << k << ", " << n << " points";
    // Both start at the lowest-x (then lowest-y) point and run counter-clockwise.
    for (std::size_t i = 0; i < fast.size(); ++i) {
      EXPECT_LE((fast[i] - slow[i]).norm(), 1e-12) << "case " << k << ", vertex " << i;
    }
  }
  // Past the filter's 64 points: all on one axis-parallel or diagonal line (the hull is the two
  // ends), and all at one point.
  std::vector<Eigen::Vector2d> along_x, diagonal, one(100, Eigen::Vector2d(0.3, -0.2));
  for (int i = 0; i < 100; ++i) {
    along_x.emplace_back(0.01 * ((i * 37) % 100), 0.5);
    diagonal.emplace_back(0.01 * ((i * 37) % 100), 0.01 * ((i * 37) % 100));
  }
  EXPECT_EQ(convex_hull_2d(along_x), (std::vector<Eigen::Vector2d>{{0.0, 0.5}, {0.99, 0.5}}));
  EXPECT_EQ(convex_hull_2d(diagonal), (std::vector<Eigen::Vector2d>{{0.0, 0.0}, {0.99, 0.99}}));
  EXPECT_EQ(convex_hull_2d(one), (std::vector<Eigen::Vector2d>{{0.3, -0.2}}));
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
