// Hand-worked distance cases, degenerate cores against their equivalents, and the gradient
// d(distance)/d(p_A) = n_BA against finite differences.

#include "geometry/distance.hpp"
#include "tests/geometry/test_util.hpp"

namespace hurdle::geometry {
namespace {

using Eigen::Vector3d;

void expect_vec(const Vector3d& a, const Vector3d& b, double tol = 1e-12) {
  EXPECT_LE((a - b).norm(), tol) << "got [" << a.transpose() << "], expected [" << b.transpose()
                                 << "]";
}

TEST(Distance, SeparatedSpheres) {
  const SsvDistance d = distance(Ssv::point({0, 0, 0}, 0.5), Ssv::point({3, 0, 0}, 1.0));
  EXPECT_DOUBLE_EQ(d.distance, 1.5);
  EXPECT_DOUBLE_EQ(d.core_distance, 3.0);
  expect_vec(d.n_BA, {-1, 0, 0});
  expect_vec(d.p_surface_A, {0.5, 0, 0});
  expect_vec(d.p_surface_B, {2, 0, 0});
}

TEST(Distance, OverlappingCapsulesAreNegative) {
  const SsvDistance d =
      distance(Ssv::line({0, 0, 0}, {1, 0, 0}, 0.3), Ssv::line({0.5, 0.4, -1}, {0.5, 0.4, 1}, 0.2));
  EXPECT_NEAR(d.distance, -0.1, 1e-15);
  expect_vec(d.p_core_A, {0.5, 0, 0});
  expect_vec(d.p_core_B, {0.5, 0.4, 0});
}

TEST(Distance, CrossingSegments) {
  const SsvDistance d =
      distance(Ssv::line({-1, 0, 0}, {1, 0, 0}, 0.1), Ssv::line({0, -1, 0}, {0, 1, 0}, 0.2));
  EXPECT_EQ(d.core_distance, 0.0);
  EXPECT_NEAR(d.distance, -0.3, 1e-15);
  expect_vec(d.p_core_A, Vector3d::Zero());
  expect_vec(d.p_core_B, Vector3d::Zero());
  // The common normal of the two segments, finite and unit.
  EXPECT_NEAR(std::abs(d.n_BA.z()), 1.0, 1e-12);
}

TEST(Distance, SkewAndParallelSegments) {
  SsvDistance d =
      distance(Ssv::line({-1, 0, 0}, {1, 0, 0}, 0), Ssv::line({0, -1, 1}, {0, 1, 1}, 0));
  EXPECT_DOUBLE_EQ(d.distance, 1.0);
  expect_vec(d.n_BA, {0, 0, -1});
  // Parallel, overlapping in x: any pair of the overlap; distance is exact.
  d = distance(Ssv::line({0, 0, 0}, {1, 0, 0}, 0), Ssv::line({0.5, 1, 0}, {2, 1, 0}, 0));
  EXPECT_DOUBLE_EQ(d.distance, 1.0);
  EXPECT_GE(d.p_core_A.x(), 0.5 - 1e-12);
  // Parallel, disjoint in x: end to end.
  d = distance(Ssv::line({0, 0, 0}, {1, 0, 0}, 0), Ssv::line({2, 1, 0}, {3, 1, 0}, 0));
  EXPECT_DOUBLE_EQ(d.distance, std::sqrt(2.0));
  expect_vec(d.p_core_A, {1, 0, 0});
  expect_vec(d.p_core_B, {2, 1, 0});
  // Collinear overlapping.
  d = distance(Ssv::line({0, 0, 0}, {2, 0, 0}, 0), Ssv::line({1, 0, 0}, {3, 0, 0}, 0));
  EXPECT_EQ(d.core_distance, 0.0);
  EXPECT_NEAR(d.n_BA.norm(), 1.0, 1e-12);
  EXPECT_NEAR(d.n_BA.x(), 0.0, 1e-12);  // perpendicular to the common line
}

TEST(Distance, SegmentPiercingTriangle) {
  const Ssv tri = Ssv::triangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0.05);
  const Ssv seg = Ssv::line({0.25, 0.25, -1}, {0.25, 0.25, 1}, 0.05);
  const SsvDistance d = distance(seg, tri);
  EXPECT_EQ(d.core_distance, 0.0);
  EXPECT_NEAR(d.distance, -0.1, 1e-15);
  expect_vec(d.p_core_A, {0.25, 0.25, 0});
  expect_vec(d.n_BA.cwiseAbs(), {0, 0, 1});  // the triangle's normal
  // Beside the triangle: nearest to the hypotenuse edge.
  const SsvDistance e = distance(Ssv::line({1, 1, -1}, {1, 1, 1}, 0), tri.with_radius(0));
  EXPECT_NEAR(e.distance, std::sqrt(0.5), 1e-15);
  expect_vec(e.p_core_B, {0.5, 0.5, 0});
}

TEST(Distance, PointOverTriangleAndEdges) {
  const Ssv tri = Ssv::triangle({0, 0, 0}, {2, 0, 0}, {0, 2, 0}, 0);
  SsvDistance d = distance(Ssv::point({0.5, 0.5, 3}, 0), tri);
  EXPECT_DOUBLE_EQ(d.distance, 3.0);
  expect_vec(d.p_core_B, {0.5, 0.5, 0});
  d = distance(Ssv::point({-1, -1, 0}, 0), tri);
  EXPECT_DOUBLE_EQ(d.distance, std::sqrt(2.0));
  expect_vec(d.p_core_B, {0, 0, 0});
  d = distance(Ssv::point({3, 3, 0}, 0), tri);
  EXPECT_NEAR(d.distance, std::sqrt(8.0), 1e-15);
  expect_vec(d.p_core_B, {1, 1, 0});
}

TEST(Distance, CoplanarTriangles) {
  const Ssv a = Ssv::triangle({0, 0, 0}, {2, 0, 0}, {0, 2, 0}, 0.1);
  // Overlapping (edges cross).
  SsvDistance d = distance(a, Ssv::triangle({1, -1, 0}, {1, 1, 0}, {3, 0, 0}, 0.1));
  EXPECT_EQ(d.core_distance, 0.0);
  EXPECT_NEAR(d.distance, -0.2, 1e-15);
  // One inside the other (no edges cross).
  d = distance(a, Ssv::triangle({0.2, 0.2, 0}, {0.5, 0.2, 0}, {0.2, 0.5, 0}, 0.1));
  EXPECT_EQ(d.core_distance, 0.0);
  // Apart in the plane.
  d = distance(a, Ssv::triangle({3, 0, 0}, {4, 0, 0}, {3, 1, 0}, 0.0));
  EXPECT_NEAR(d.core_distance, 1.0, 1e-15);
  // Parallel planes, overlapping footprints.
  d = distance(a, Ssv::triangle({0.2, 0.2, 0.7}, {0.5, 0.2, 0.7}, {0.2, 0.5, 0.7}, 0.0));
  EXPECT_NEAR(d.core_distance, 0.7, 1e-15);
  expect_vec(d.n_BA, {0, 0, -1});
}

TEST(Distance, IdenticalPrimitivesOverlapByBothRadii) {
  const Ssv shapes[] = {Ssv::point({1, 2, 3}, 0.1), Ssv::line({1, 2, 3}, {2, 2, 3}, 0.1),
                        Ssv::triangle({1, 2, 3}, {2, 2, 3}, {1, 3, 3}, 0.1)};
  for (const Ssv& s : shapes) {
    const SsvDistance d = distance(s, s);
    EXPECT_EQ(d.core_distance, 0.0) << describe(s);
    EXPECT_NEAR(d.distance, -0.2, 1e-15);
    EXPECT_TRUE(d.n_BA.allFinite());
    EXPECT_NEAR(d.n_BA.norm(), 1.0, 1e-12);
  }
}

TEST(Distance, DegenerateCoresEqualTheirEquivalents) {
  test::Random rnd(11);
  const Ssv zero_line = Ssv::line({1, 1, 1}, {1, 1, 1}, 0.1);
  const Ssv as_point = Ssv::point({1, 1, 1}, 0.1);
  const Ssv collinear = Ssv::triangle({0, 0, 0}, {1, 0, 0}, {3, 0, 0}, 0.1);
  const Ssv as_line = Ssv::line({0, 0, 0}, {3, 0, 0}, 0.1);
  const Ssv collapsed = Ssv::triangle({2, 0, 1}, {2, 0, 1}, {2, 0, 1}, 0.1);
  const Ssv as_point2 = Ssv::point({2, 0, 1}, 0.1);
  for (int k = 0; k < 2000; ++k) {
    std::string kind;
    const SsvType t = static_cast<SsvType>(k % 3);
    const Ssv other = test::random_ssv(rnd, t, rnd.in_ball(3.0), rnd.log_uniform(1e-3, 2.0));
    EXPECT_NEAR(distance(zero_line, other).distance, distance(as_point, other).distance, 1e-12);
    EXPECT_NEAR(distance(collinear, other).distance, distance(as_line, other).distance, 1e-12);
    EXPECT_NEAR(distance(collapsed, other).distance, distance(as_point2, other).distance, 1e-12);
  }
}

// d(distance)/d(p_A) = n_BA: translate A and compare with a central difference.
TEST(Distance, GradientMatchesFiniteDifferences) {
  test::Random rnd(5);
  int checked = 0;
  for (int k = 0; k < 3000; ++k) {
    const SsvType ta = static_cast<SsvType>(k % 3), tb = static_cast<SsvType>((k / 3) % 3);
    const Ssv a = test::random_ssv(rnd, ta, Vector3d::Zero(), 1.0);
    const Ssv b = test::random_ssv(rnd, tb, rnd.unit() * rnd.uniform(0.5, 3.0), 1.0);
    const SsvDistance d = distance(a, b);
    if (d.core_distance < 1e-3) continue;
    const double h = 1e-6;
    Vector3d fd;
    for (int i = 0; i < 3; ++i) {
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.translation()[i] = h;
      const double plus = distance(a.transformed(X), b).distance;
      X.translation()[i] = -h;
      const double minus = distance(a.transformed(X), b).distance;
      fd[i] = (plus - minus) / (2 * h);
    }
    EXPECT_LE((fd - d.n_BA).norm(), 1e-5) << describe(a) << " vs " << describe(b);
    ++checked;
  }
  EXPECT_GT(checked, 2000);
}

}  // namespace
}  // namespace hurdle::geometry
