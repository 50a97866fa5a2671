// TrueClearance (Embree BVH candidates, branch-and-bound) against its brute-force peer (every
// triangle of every obstacle, exact double-precision parity) for seeded random solid sets among
// boxes, prisms, cylinders and spheres, one of them moving; solids wholly inside an obstacle and
// an obstacle wholly inside a solid.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "datasets/ground_truth.hpp"
#include "datasets/scene.hpp"

namespace hurdle::datasets {
namespace {

using Eigen::Vector3d;
using geometry::ConvexSolid;

SceneObstacle obstacle(int id, ShapeKind kind, const Vector3d& size, const Vector3d& at,
                       double yaw) {
  SceneObstacle o;
  o.id = id;
  o.shape.kind = kind;
  o.shape.size = size;
  if (kind != ShapeKind::kMesh) o.shape.mesh_O = shape_mesh(kind, size);
  o.X_WO.linear() = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  o.X_WO.translation() = at;
  return o;
}

Scene test_scene() {
  Scene s;
  s.name = "ground-truth test";
  s.obstacles.push_back(obstacle(1, ShapeKind::kBox, {0.08, 0.35, 0.161}, {0.5, -0.2, 0}, 0.1));
  s.obstacles.push_back(obstacle(2, ShapeKind::kPrism, {0.09, 0.13, 0.30}, {0.6, 0.2, 0}, -0.3));
  s.obstacles.push_back(obstacle(3, ShapeKind::kCylinder, {0.06, 0, 0.25}, {0.2, 0.3, 0}, 0.0));
  s.obstacles.push_back(obstacle(4, ShapeKind::kSphere, {0.07, 0.07, 0.07}, {0.3, -0.4, 0}, 0.0));
  // Moving across the others from t = 0.5 s at 0.4 m/s.
  SceneObstacle moving = obstacle(5, ShapeKind::kBox, {0.2, 0.2, 0.2}, {0.0, -0.6, 0}, 0.4);
  moving.v_W = Vector3d(0.1, 0.4, 0.0);
  moving.move_from = 0.5;
  s.obstacles.push_back(moving);
  // Not convex: two boxes 10 cm apart as one closed mesh.
  SceneObstacle pair = obstacle(6, ShapeKind::kMesh, Vector3d::Zero(), {0.75, -0.5, 0.0}, 0.2);
  pair.shape.mesh_O = shape_mesh(ShapeKind::kBox, {0.06, 0.06, 0.12});
  geometry::TriangleMesh second = pair.shape.mesh_O;
  for (Vector3d& v : second.vertices) v.y() += 0.16;
  pair.shape.mesh_O.append(second);
  s.obstacles.push_back(pair);
  return s;
}

std::vector<ConvexSolid> random_solids(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 1.0);
  std::vector<ConvexSolid> out;
  for (int i = 0; i < n; ++i) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    X.translation() = Vector3d(-0.2 + 1.0 * pos(rng), -0.8 + 1.4 * pos(rng), 0.4 * pos(rng));
    if (i % 2 == 0) {
      out.push_back(ConvexSolid::box(
          X, Vector3d(0.02 + 0.2 * pos(rng), 0.02 + 0.15 * pos(rng), 0.01 + 0.05 * pos(rng))));
    } else {
      out.push_back(ConvexSolid::cylinder(X, 0.02 + 0.05 * pos(rng), 0.05 + 0.3 * pos(rng)));
    }
  }
  return out;
}

void expect_same(const std::vector<SolidClearance>& fast, const std::vector<SolidClearance>& ref,
                 const std::string& what) {
  ASSERT_EQ(fast.size(), ref.size());
  for (std::size_t i = 0; i < fast.size(); ++i) {
    EXPECT_NEAR(fast[i].distance, ref[i].distance, 1e-9) << what << ", solid " << i;
    EXPECT_EQ(fast[i].intersecting, ref[i].intersecting) << what << ", solid " << i;
    EXPECT_EQ(fast[i].beyond, ref[i].beyond) << what << ", solid " << i;
    EXPECT_EQ(fast[i].floor_distance, ref[i].floor_distance) << what << ", solid " << i;
    if (!fast[i].intersecting && !fast[i].beyond) {
      EXPECT_EQ(fast[i].obstacle_id, ref[i].obstacle_id) << what << ", solid " << i;
      EXPECT_NEAR((fast[i].p_solid_W - fast[i].p_obstacle_W).norm(), fast[i].distance, 1e-9);
    }
  }
}

// Both paths: convex obstacles as hulls (the default) and every obstacle by BVH candidates.
class TrueClearancePaths : public ::testing::TestWithParam<bool> {};

TEST_P(TrueClearancePaths, MatchBruteForceOnRandomSolidsIncludingAMovingObstacle) {
  const Scene scene = test_scene();
  TrueClearance::Options options;
  options.convex_hulls = GetParam();
  const TrueClearance gt(scene, options);
  EXPECT_EQ(gt.obstacle_count(), 6);
  EXPECT_EQ(gt.convex_obstacle_count(), GetParam() ? 5 : 0);
  std::mt19937 rng(1216);
  int intersecting = 0, separated = 0, beyond = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const std::vector<ConvexSolid> solids = random_solids(rng, 12);
    for (double t : {0.0, 0.9, 1.7}) {
      const auto fast = gt.query(solids, t);
      const auto ref = gt.query_brute_force(solids, t);
      expect_same(fast, ref, "trial " + std::to_string(trial) + ", t = " + std::to_string(t));
      // The least over the solids: exact for the one returned, lower bounds for the others.
      std::vector<SolidClearance> least;
      const int arg = gt.query_least(solids, t, least);
      double ref_least = 1e9;
      for (const SolidClearance& c : ref) ref_least = std::min(ref_least, c.distance);
      ASSERT_GE(arg, 0);
      EXPECT_NEAR(least[static_cast<std::size_t>(arg)].distance, ref_least, 1e-9);
      EXPECT_EQ(least[static_cast<std::size_t>(arg)].intersecting, ref_least == 0.0);
      for (std::size_t i = 0; i < solids.size(); ++i) {
        EXPECT_LE(least[i].distance, ref[i].distance + 1e-9);
        if (!least[i].beyond) {
          EXPECT_NEAR(least[i].distance, ref[i].distance, 1e-9);
        }
        EXPECT_EQ(least[i].floor_distance, ref[i].floor_distance);
      }
      for (const SolidClearance& c : fast) {
        intersecting += c.intersecting;
        beyond += c.beyond;
        separated += !c.intersecting && !c.beyond;
      }
    }
  }
  EXPECT_GT(intersecting, 100);
  EXPECT_GT(separated, 1000);
  // With a cut-off shorter than the scene, some solids get only the lower bound.
  options.max_distance = 0.05;
  const TrueClearance cut(scene, options);
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<ConvexSolid> solids = random_solids(rng, 12);
    const auto fast = cut.query(solids, 1.0);
    expect_same(fast, cut.query_brute_force(solids, 1.0), "cut-off trial " + std::to_string(trial));
    for (const SolidClearance& c : fast) {
      beyond += c.beyond;
      if (c.beyond) {
        EXPECT_EQ(c.distance, 0.05);
      }
    }
  }
  EXPECT_GT(beyond, 20);
}

INSTANTIATE_TEST_SUITE_P(HullsAndBvh, TrueClearancePaths, ::testing::Bool());

TEST(TrueClearance, TheMovingObstacleIsWhereItsMotionPutsIt) {
  Scene scene;
  scene.obstacles.push_back(test_scene().obstacles[4]);
  const TrueClearance gt(scene);
  const SceneObstacle& m = scene.obstacles.back();
  // A small box 5 cm in front of the moving box's +x face, wherever the box is at t.
  for (double t : {0.0, 0.5, 1.0, 2.0}) {
    const Eigen::Isometry3d X_WO = m.pose_at(t);
    const ConvexSolid probe = ConvexSolid::box(
        X_WO * Eigen::Translation3d(0.1 + 0.05 + 0.01, 0.0, 0.1), Vector3d(0.02, 0.02, 0.02));
    const auto c = gt.query(std::vector<ConvexSolid>{probe}, t);
    EXPECT_NEAR(c[0].distance, 0.05, 1e-9) << "t = " << t;
    EXPECT_EQ(c[0].obstacle_id, 5) << "t = " << t;
  }
}

TEST_P(TrueClearancePaths, SolidInsideAnObstacleAndObstacleInsideASolid) {
  const Scene scene = test_scene();
  TrueClearance::Options options;
  options.convex_hulls = GetParam();
  const TrueClearance gt(scene, options);
  const SceneObstacle& box = scene.obstacles[0];
  // A 2 cm cube in the middle of the 16 cm high box: no triangle near it, but inside.
  const ConvexSolid inner =
      ConvexSolid::box(box.X_WO * Eigen::Translation3d(0, 0, 0.08), Vector3d(0.02, 0.02, 0.02));
  // A box enclosing the sphere (radius 7 cm) with 2 cm to spare.
  const SceneObstacle& sphere = scene.obstacles[3];
  const ConvexSolid outer =
      ConvexSolid::box(sphere.X_WO * Eigen::Translation3d(0, 0, 0.07), Vector3d(0.18, 0.18, 0.18));
  // A 2 cm cube inside one box of the non-convex pair (parity decides it on either path).
  const ConvexSolid in_pair = ConvexSolid::box(
      scene.obstacles[5].X_WO * Eigen::Translation3d(0, 0.16, 0.06), Vector3d(0.02, 0.02, 0.02));
  const std::vector<ConvexSolid> solids{inner, outer, in_pair};
  const auto fast = gt.query(solids, 0.0);
  EXPECT_TRUE(fast[2].intersecting);
  EXPECT_EQ(fast[2].obstacle_id, 6);
  EXPECT_TRUE(fast[0].intersecting);
  EXPECT_EQ(fast[0].obstacle_id, 1);
  EXPECT_TRUE(fast[1].intersecting);
  EXPECT_EQ(fast[1].obstacle_id, 4);
  expect_same(fast, gt.query_brute_force(solids, 0.0), "containment");
  // The same cube beside the box is separated.
  const ConvexSolid beside =
      ConvexSolid::box(box.X_WO * Eigen::Translation3d(0.1, 0, 0.08), Vector3d(0.02, 0.02, 0.02));
  const auto c = gt.query(std::vector<ConvexSolid>{beside}, 0.0);
  EXPECT_FALSE(c[0].intersecting);
  EXPECT_NEAR(c[0].distance, 0.1 - 0.04 - 0.01, 1e-9);
}

TEST(TrueClearance, FloorDistanceIsTheLowestPoint) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitX()).toRotationMatrix();  // axis along y
  X.translation() = Vector3d(0, 0, 0.03);
  const ConvexSolid lying = ConvexSolid::cylinder(X, 0.05, 0.3);
  Vector3d p;
  EXPECT_NEAR(floor_distance(lying, &p), -0.02, 1e-12);
  EXPECT_NEAR(p.z(), -0.02, 1e-12);
  const TrueClearance empty(Scene{});
  const auto c = empty.query(std::vector<ConvexSolid>{lying}, 0.0);
  EXPECT_TRUE(c[0].beyond);
  EXPECT_EQ(c[0].obstacle_id, -1);
  EXPECT_NEAR(c[0].floor_distance, -0.02, 1e-12);
}

TEST(TrueClearance, BadInputIsRejected) {
  TrueClearance::Options o;
  o.max_distance = -1.0;
  EXPECT_THROW(TrueClearance(test_scene(), o), std::invalid_argument);
  Scene bad = test_scene();
  bad.obstacles[1].shape.mesh_O.triangles.clear();
  EXPECT_THROW(TrueClearance{bad}, std::invalid_argument);
  const TrueClearance gt(test_scene());
  EXPECT_THROW(gt.query(std::vector<ConvexSolid>{}, NAN), std::invalid_argument);
}

}  // namespace
}  // namespace hurdle::datasets
