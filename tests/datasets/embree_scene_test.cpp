// Embree renders and ground-truth queries against analytic geometry and brute force.

#include <random>

#include <gtest/gtest.h>

#include "datasets/embree_scene.hpp"
#include "geometry/distance.hpp"

namespace hurdle::datasets {
namespace {

using Eigen::Vector3d;

// A head camera: at height h, pitched down by `pitch` about its x axis, looking along W's x.
Eigen::Isometry3d head_camera(const Vector3d& p, double pitch) {
  Eigen::Matrix3d R_W_level;  // optical frame looking along +x: z_C = x_W, x_C = -y_W, y_C = -z_W
  R_W_level << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R_W_level * Eigen::AngleAxisd(-pitch, Vector3d::UnitX()).toRotationMatrix();
  X.translation() = p;
  return X;
}

TEST(EmbreeScene, FloorDepthMatchesTheAnalyticPlaneInEveryPixel) {
  const EmbreeScene es(builtin_scene("flat"));
  Intrinsics K;
  for (double pitch : {0.3, 0.58, 1.2}) {
    const Eigen::Isometry3d X_WC = head_camera({0.2, -0.1, 1.75}, pitch);
    const DepthImage img = es.render(K, X_WC);
    int hits = 0;
    double worst = 0.0;
    for (int v = 0; v < K.height; ++v) {
      for (int u = 0; u < K.width; ++u) {
        const Vector3d d = X_WC.linear() * Vector3d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
        double expected = 0.0;  // misses: above the horizon or beyond the floor's edge
        if (d.z() < 0) {
          const double t = -X_WC.translation().z() / d.z();
          const Vector3d p = X_WC.translation() + t * d;
          if (std::abs(p.x()) < 20 && std::abs(p.y()) < 20) expected = t;
        }
        if (expected > 0) ++hits;
        if (std::abs(std::abs(expected) - 20.0) < 1e-3) continue;  // at the floor's edge
        worst = std::max(worst, std::abs(img.at(u, v) - expected));
      }
    }
    EXPECT_LE(worst, 1e-6) << "pitch " << pitch;
    EXPECT_GT(hits, K.width * K.height / 4);
  }
}

// The exp1 box's silhouette: a pixel is labelled with the obstacle iff its ray meets the box
// (analytic slab test in double precision) before the floor.
TEST(EmbreeScene, BoxSilhouetteLandsOnTheRightPixels) {
  const Scene scene = builtin_scene("exp1");
  const EmbreeScene es(scene);
  Intrinsics K;
  const Eigen::Isometry3d X_WC = head_camera({0.0, 0.05, 1.75}, 0.58);
  std::vector<int> labels;
  const DepthImage img = es.render(K, X_WC, &labels);
  const auto& box = scene.obstacles[0];
  const Vector3d lo = box.X_WO.translation() + Vector3d(-0.04, -0.175, 0.0);
  const Vector3d hi = box.X_WO.translation() + Vector3d(0.04, 0.175, 0.161);
  int inside = 0, mismatched = 0;
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const Vector3d o = X_WC.translation();
      const Vector3d d = X_WC.linear() * Vector3d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      double t0 = 0, t1 = 1e9;
      for (int k = 0; k < 3; ++k) {
        const double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
        t0 = std::max(t0, std::min(a, b));
        t1 = std::min(t1, std::max(a, b));
      }
      const bool hits_box = t0 <= t1;
      const bool labelled = labels[static_cast<std::size_t>(v) * K.width + u] == box.id;
      if (hits_box) {
        ++inside;
        if (labelled) {
          EXPECT_NEAR(img.at(u, v), t0, 1e-5);
        }
      }
      // Rays within 1e-6 of an edge may go either way in float.
      if (hits_box != labelled && t1 - t0 > 1e-6) ++mismatched;
    }
  }
  EXPECT_GT(inside, 1000);
  EXPECT_EQ(mismatched, 0);
}

TEST(EmbreeScene, ClosestPointMatchesBruteForceAndIsSigned) {
  const Scene scene = builtin_scene("random:3");
  const EmbreeScene es(scene);
  std::vector<geometry::TriangleMesh> meshes;
  for (const auto& o : scene.obstacles) meshes.push_back(o.mesh_W(0.0));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 300; ++k) {
    const Vector3d p(2.9 + 2.5 * u(rng), 0.9 * u(rng), 0.5 + 0.5 * u(rng));
    double best = 1e9;
    for (const auto& m : meshes) {
      for (const auto& [a, b, c] : m.triangles) {
        const Vector3d q = geometry::core::closest_point_on_triangle(
            p, m.vertices[static_cast<std::size_t>(a)], m.vertices[static_cast<std::size_t>(b)],
            m.vertices[static_cast<std::size_t>(c)]);
        best = std::min(best, (q - p).norm());
      }
    }
    const auto c = es.closest_point(p);
    ASSERT_NEAR(std::abs(c.distance), best, 1e-9);
    ASSERT_NEAR((c.p_W - p).norm(), best, 1e-9);
  }
  // SSVs against brute force over all triangles (outside the obstacles: unsigned equals signed).
  for (int k = 0; k < 100; ++k) {
    const Vector3d a(2.9 + 2.5 * u(rng), 0.9 * u(rng), 1.3 + 0.2 * u(rng));
    const geometry::Ssv ssv =
        k % 2 ? geometry::Ssv::line(a, a + Vector3d(0.3 * u(rng), 0.3 * u(rng), 0.1 * u(rng)), 0.02)
              : geometry::Ssv::triangle(a, a + Vector3d(0.2, 0.1 * u(rng), 0),
                                        a + Vector3d(0, 0.2, 0.1 * u(rng)), 0.01);
    double best = 1e9;
    for (const auto& m : meshes) {
      for (const auto& [i, j, l] : m.triangles) {
        best = std::min(best, geometry::distance(ssv.with_radius(0.0),
                                                 geometry::Ssv::triangle(
                                                     m.vertices[static_cast<std::size_t>(i)],
                                                     m.vertices[static_cast<std::size_t>(j)],
                                                     m.vertices[static_cast<std::size_t>(l)], 0.0))
                                  .core_distance);
      }
    }
    const auto c = es.closest_to_ssv(ssv);
    if (best > 1e-9) {
      ASSERT_NEAR(c.distance, best - ssv.radius(), 1e-9) << describe(ssv);
    }
  }
  // Inside a box: negative, by the distance to its nearest face.
  const Scene exp1 = builtin_scene("exp1");
  const double y0 = exp1.obstacles.at(0).X_WO.translation().y();  // the box's centre line
  const EmbreeScene e1(exp1);
  const auto in = e1.closest_point({1.2 + 0.01, y0, 0.1});
  EXPECT_NEAR(in.distance, -0.03, 1e-9);
  EXPECT_EQ(in.obstacle_id, 1);
  const auto out = e1.closest_point({1.2, y0, 0.5});
  EXPECT_NEAR(out.distance, 0.5 - 0.161, 1e-9);
  // SSVs and meshes: a capsule above the box, a box mesh beside it.
  const auto cap = e1.closest_to_ssv(geometry::Ssv::line({1.0, -1, 0.3}, {1.4, 1, 0.3}, 0.05));
  EXPECT_NEAR(cap.distance, 0.3 - 0.161 - 0.05, 1e-9);
  const auto pierce = e1.closest_to_ssv(geometry::Ssv::line({1.2, -1, 0.1}, {1.2, 1, 0.1}, 0.02));
  EXPECT_LT(pierce.distance, 0.0);
  geometry::TriangleMesh link = shape_mesh(ShapeKind::kBox, {0.2, 0.1, 0.05});
  for (auto& v : link.vertices) v += Vector3d(1.2 - 0.04 - 0.1 - 0.07, y0, 0.02);
  EXPECT_NEAR(e1.closest_to_mesh(link).distance, 0.07, 1e-9);
  // No obstacles: infinite distance.
  EXPECT_TRUE(std::isinf(EmbreeScene(builtin_scene("flat")).closest_point({0, 0, 1}).distance));
}

TEST(EmbreeScene, SurfaceSamplesAndTheirVisiblePart) {
  const EmbreeScene es(builtin_scene("exp1"));
  const auto samples = es.surface_samples(1, 20000, 1);
  // Box area 2(0.08*0.35 + 0.08*0.161 + 0.35*0.161) = 0.19446 m^2
  EXPECT_NEAR(static_cast<double>(samples.size()), 0.19446 * 20000, 60);
  for (const auto& p : samples) ASSERT_LE(std::abs(es.closest_point(p).distance), 1e-9);
  Intrinsics K;
  const auto seen = es.visible(samples, K, head_camera({0.0, 0.0, 1.75}, 0.58));
  EXPECT_GT(seen.size(), samples.size() / 5);
  // The box stands right of the camera's path: its front, top and one end face are seen.
  EXPECT_LT(seen.size(), samples.size() * 6 / 10);
  for (const auto& p : seen) EXPECT_LT(p.x(), 1.2 + 0.04 - 1e-6);  // never the back face
  EXPECT_THROW(es.surface_samples(42, 100, 1), std::out_of_range);
}

TEST(EmbreeScene, RejectsBadIntrinsics) {
  const EmbreeScene es(builtin_scene("flat"));
  Intrinsics K;
  K.fx = -1;
  EXPECT_THROW(es.render(K, Eigen::Isometry3d::Identity()), std::invalid_argument);
  K = Intrinsics{};
  K.width = 0;
  EXPECT_THROW(es.render(K, Eigen::Isometry3d::Identity()), std::invalid_argument);
}

}  // namespace
}  // namespace hurdle::datasets
