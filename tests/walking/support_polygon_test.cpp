#include <cmath>
#include <random>

#include <gmock/gmock.h>

#include "walking/support_polygon.hpp"

namespace hurdle::walking {
namespace {

// Brute force: the boundary sampled densely, inside by the crossing-number test.
bool inside_brute(const ConvexPolygon& p, const Eigen::Vector2d& q) {
  bool in = false;
  for (int i = 0, j = p.n - 1; i < p.n; j = i++) {
    const Eigen::Vector2d &a = p.v[i], &b = p.v[j];
    if ((a.y() > q.y()) != (b.y() > q.y()) &&
        q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      in = !in;
    }
  }
  return in;
}
// The exact distance to the boundary, written differently from the library: the nearer end point,
// or the perpendicular distance where the foot of the perpendicular falls inside the edge.
double boundary_distance_exact(const ConvexPolygon& p, const Eigen::Vector2d& q) {
  double d = 1e9;
  for (int i = 0; i < p.n; ++i) {
    const Eigen::Vector2d &a = p.v[i], &b = p.v[(i + 1) % p.n];
    d = std::min({d, (q - a).norm(), (q - b).norm()});
    const Eigen::Vector2d e = (b - a).normalized();
    const double along = (q - a).dot(e);
    if (along > 0 && along < (b - a).norm()) {
      d = std::min(d, std::abs(e.x() * (q - a).y() - e.y() * (q - a).x()));
    }
  }
  return d;
}
double boundary_distance_brute(const ConvexPolygon& p, const Eigen::Vector2d& q) {
  double d = 1e9;
  for (int i = 0; i < p.n; ++i) {
    const Eigen::Vector2d &a = p.v[i], &b = p.v[(i + 1) % p.n];
    for (int k = 0; k <= 2000; ++k) d = std::min(d, (a + (b - a) * (k / 2000.0) - q).norm());
  }
  return d;
}

TEST(SupportPolygon, FootRectangleAndHull) {
  const ConvexPolygon f = foot_polygon({0.0, 0.09, 0.0}, 0.22, 0.14);
  ASSERT_EQ(f.n, 4);
  EXPECT_NEAR(signed_distance(f, {0.0, 0.09}), 0.07, 1e-15);
  EXPECT_NEAR(signed_distance(f, {0.11, 0.09}), 0.0, 1e-15);
  EXPECT_NEAR(signed_distance(f, {0.21, 0.09}), -0.10, 1e-15);
  const ConvexPolygon h = convex_hull(f, foot_polygon({0.3, -0.09, 0.0}, 0.22, 0.14));
  EXPECT_EQ(h.n, 6);
  EXPECT_GT(signed_distance(h, {0.15, 0.0}), 0.05);
  // Counter-clockwise.
  double area2 = 0;
  for (int i = 0; i < h.n; ++i) {
    const Eigen::Vector2d &a = h.v[i], &b = h.v[(i + 1) % h.n];
    area2 += a.x() * b.y() - a.y() * b.x();
  }
  EXPECT_GT(area2, 0.0);
}

TEST(SupportPolygon, SignedDistanceMatchesBruteForce) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    const FootPose a{0.3 * u(rng), 0.3 * u(rng), M_PI * u(rng)};
    const FootPose b{0.3 * u(rng), 0.3 * u(rng), M_PI * u(rng)};
    const ConvexPolygon single = foot_polygon(a, 0.22, 0.14);
    const ConvexPolygon hull = convex_hull(single, foot_polygon(b, 0.22, 0.14));
    for (const ConvexPolygon* p : {&single, &hull}) {
      for (int k = 0; k < 10; ++k) {
        const Eigen::Vector2d q(0.5 * u(rng), 0.5 * u(rng));
        const double d = signed_distance(*p, q);
        const double sign = inside_brute(*p, q) ? 1.0 : -1.0;
        ASSERT_NEAR(d, sign * boundary_distance_exact(*p, q), 1e-12) << "trial " << trial;
        if (trial % 10 == 0) {  // dense boundary sampling, step <= 0.4 mm
          const double brute = sign * boundary_distance_brute(*p, q);
          ASSERT_NEAR(d, brute, 2e-4) << "trial " << trial;
          ASSERT_LE(std::abs(d), std::abs(brute) + 1e-9) << "never beyond the sampled distance";
        }
      }
    }
  }
}

TEST(SupportPolygon, SeparationMatchesBruteForce) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const ConvexPolygon a = foot_polygon({0.4 * u(rng), 0.4 * u(rng), M_PI * u(rng)}, 0.22, 0.14);
    const ConvexPolygon b = foot_polygon({0.4 * u(rng), 0.4 * u(rng), M_PI * u(rng)}, 0.22, 0.14);
    double brute = 1e9;
    bool overlap = false;
    for (int i = 0; i < 4; ++i) {
      for (int k = 0; k <= 400; ++k) {
        const Eigen::Vector2d p = a.v[i] + (a.v[(i + 1) % 4] - a.v[i]) * (k / 400.0);
        brute = std::min(brute, -signed_distance(b, p));
        overlap = overlap || signed_distance(b, p) >= 0.0;
      }
    }
    for (int i = 0; i < 4; ++i) overlap = overlap || signed_distance(a, b.v[i]) >= 0.0;
    const double s = separation(a, b);
    if (overlap) {
      EXPECT_LE(s, 1e-12) << "trial " << trial;
    } else {
      EXPECT_NEAR(s, brute, 1e-3) << "trial " << trial;
      EXPECT_LE(s, brute + 1e-9);
    }
  }
}

}  // namespace
}  // namespace hurdle::walking
