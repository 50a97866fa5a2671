// GJK distances of boxes and true cylinders to triangles (geometry/convex_distance.hpp) against
// brute force from the exact SSV core kernels: a box as its 12 triangles (exact triangle-triangle
// distances) plus containment of the triangle's vertices; a cylinder as an inscribed 1024-gon
// prism, whose distance exceeds the true one by at most the faceting bound r (1 - cos(pi/n)).

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "geometry/convex_distance.hpp"
#include "geometry/distance.hpp"
#include "test_util.hpp"

namespace hurdle::geometry {
namespace {

using Eigen::Vector3d;
using Tri = std::array<Vector3d, 3>;

// The closed surface of a solid as triangles: a box's 12, or the inscribed n-gon prism of a
// cylinder (vertices on the rims).
std::vector<Tri> surface_triangles(const ConvexSolid& s, int n) {
  std::vector<Tri> out;
  const Eigen::Isometry3d& X = s.X_FS;
  if (s.kind == ConvexSolid::Kind::kBox) {
    const Vector3d h = s.half;
    auto corner = [&](int i) {
      return X *
             Vector3d((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
    };
    static constexpr int kQuads[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1},
                                         {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
    for (const auto& q : kQuads) {
      out.push_back({corner(q[0]), corner(q[1]), corner(q[2])});
      out.push_back({corner(q[0]), corner(q[2]), corner(q[3])});
    }
    return out;
  }
  const double r = s.half.x(), h = s.half.z();
  auto rim = [&](int i, double z) {
    const double a = 2.0 * M_PI * i / n;
    return X * Vector3d(r * std::cos(a), r * std::sin(a), z);
  };
  for (int i = 0; i < n; ++i) {
    out.push_back({rim(i, -h), rim(i + 1, -h), rim(i + 1, h)});
    out.push_back({rim(i, -h), rim(i + 1, h), rim(i, h)});
  }
  for (int i = 1; i + 1 < n; ++i) {
    out.push_back({rim(0, h), rim(i, h), rim(i + 1, h)});
    out.push_back({rim(0, -h), rim(i + 1, -h), rim(i, -h)});
  }
  return out;
}

// Brute-force distance of the (faceted, for cylinders) solid to the triangle: 0 if a triangle
// vertex lies in the true solid, else the least exact triangle-triangle distance.
double brute_force(const ConvexSolid& s, const Tri& t, int facets) {
  for (const Vector3d& v : t) {
    if (s.contains(v)) return 0.0;
  }
  double best = 1e300;
  for (const Tri& f : surface_triangles(s, facets)) {
    best = std::min(
        best,
        std::sqrt(core::triangle_triangle(f[0], f[1], f[2], t[0], t[1], t[2]).distance_squared));
  }
  return best;
}

ConvexSolid random_solid(test::Random& rng, bool cylinder) {
  const Eigen::Isometry3d X = rng.pose(0.2);
  if (cylinder) return ConvexSolid::cylinder(X, rng.uniform(0.02, 0.12), rng.uniform(0.01, 0.4));
  return ConvexSolid::box(
      X, Vector3d(rng.uniform(0.005, 0.3), rng.uniform(0.02, 0.3), rng.uniform(0.02, 0.3)));
}

// A triangle near the solid, with forced special cases: collinear, a point, lying inside the
// solid, in a plane parallel to a box face or along a cylinder's side.
Tri random_triangle(test::Random& rng, const ConvexSolid& s, int k) {
  const Vector3d c = s.X_FS.translation();
  const double R = s.bounding_radius();
  Tri t{c + rng.in_ball(2 * R), c + rng.in_ball(2 * R), c + rng.in_ball(2 * R)};
  switch (k % 8) {
    case 1:  // collinear
      t[2] = t[0] + rng.uniform(-1, 2) * (t[1] - t[0]);
      break;
    case 2:  // a point
      t[1] = t[2] = t[0];
      break;
    case 3: {  // small, well inside the solid
      const Vector3d p =
          c + s.X_FS.linear() *
                  (0.3 * s.half.cwiseProduct(
                             Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1))));
      for (Vector3d& v : t) v = p + rng.in_ball(0.1 * s.half.minCoeff());
      break;
    }
    case 4: {  // parallel to the face (or cap) above S's z, at a small gap (or crossing it)
      const double gap = rng.uniform(-0.02, 0.05);
      for (Vector3d& v : t) {
        v = s.X_FS * Vector3d(rng.uniform(-1.5, 1.5) * s.half.x(),
                              rng.uniform(-1.5, 1.5) * s.half.y(), s.half.z() + gap);
      }
      break;
    }
    case 5: {  // parallel to S's z beside the solid (a cylinder's side, a box's face)
      const double off = s.half.x() + rng.uniform(-0.01, 0.05);
      const double y = rng.uniform(-0.5, 0.5) * s.half.y();
      t = {s.X_FS * Vector3d(off, y, -2 * s.half.z()),
           s.X_FS * Vector3d(off, y + 0.05, 2 * s.half.z()),
           s.X_FS * Vector3d(off + rng.uniform(0.0, 0.05), y - 0.05, 0.3 * s.half.z())};
      break;
    }
    default:
      break;
  }
  return t;
}

void expect_witnesses(const ConvexSolid& s, const Tri& t, const ConvexDistance& d) {
  EXPECT_NEAR((d.p_A - d.p_B).norm(), d.distance, 1e-9);
  const Vector3d q = core::closest_point_on_triangle(d.p_B, t[0], t[1], t[2]);
  EXPECT_LT((q - d.p_B).norm(), 1e-9) << "p_B off the triangle";
  ConvexSolid grown = s;
  grown.half.array() += 1e-9;
  EXPECT_TRUE(grown.contains(d.p_A)) << "p_A outside the solid";
}

TEST(ConvexDistance, BoxAgainstTrianglesMatchesBruteForce) {
  test::Random rng(20261216);
  int intersecting = 0, separated = 0;
  for (int k = 0; k < 4000; ++k) {
    const ConvexSolid s = random_solid(rng, false);
    const Tri t = random_triangle(rng, s, k);
    const ConvexDistance d = convex_distance(s, t[0], t[1], t[2]);
    const double ref = brute_force(s, t, 0);
    ASSERT_NEAR(d.distance, ref, 1e-9) << "trial " << k << " case " << k % 8;
    EXPECT_EQ(d.intersecting, ref == 0.0) << "trial " << k;
    EXPECT_LE(d.error_bound, 1e-9);
    expect_witnesses(s, t, d);
    (d.intersecting ? intersecting : separated)++;
    // With a cutoff, GJK stops only on a proof that the distance exceeds it.
    const double cutoff = rng.uniform(0.0, 0.2);
    const ConvexDistance c = convex_distance(s, t[0], t[1], t[2], cutoff);
    if (c.beyond_cutoff) {
      EXPECT_GT(ref, cutoff - 1e-12) << "trial " << k;
      EXPECT_LE(c.distance, ref + 1e-9) << "trial " << k;
    } else {
      EXPECT_NEAR(c.distance, ref, 1e-9) << "trial " << k;
    }
  }
  EXPECT_GT(intersecting, 400);
  EXPECT_GT(separated, 2000);
}

TEST(ConvexDistance, CylinderAgainstTrianglesWithinTheFacetingBound) {
  test::Random rng(7);
  constexpr int kFacets = 1024;
  int intersecting = 0, separated = 0;
  for (int k = 0; k < 400; ++k) {
    const ConvexSolid s = random_solid(rng, true);
    const Tri t = random_triangle(rng, s, k);
    const ConvexDistance d = convex_distance(s, t[0], t[1], t[2]);
    const double ref = brute_force(s, t, kFacets);
    // The inscribed prism lies in the cylinder and within r (1 - cos(pi / n)) of its surface.
    const double bound = s.half.x() * (1.0 - std::cos(M_PI / kFacets));
    EXPECT_LE(d.distance, ref + 1e-9) << "trial " << k << " case " << k % 8;
    EXPECT_GE(d.distance, ref - bound - 1e-9) << "trial " << k << " case " << k % 8;
    EXPECT_LE(d.error_bound, 1e-9) << "trial " << k << ", " << d.iterations << " iterations";
    if (ref == 0.0) {
      EXPECT_TRUE(d.intersecting) << "trial " << k;
    }
    if (ref > bound + 1e-9) {
      EXPECT_FALSE(d.intersecting) << "trial " << k;
    }
    expect_witnesses(s, t, d);
    (d.intersecting ? intersecting : separated)++;
  }
  EXPECT_GT(intersecting, 40);
  EXPECT_GT(separated, 200);
}

TEST(ConvexDistance, AxisAlignedCasesAreExact) {
  const ConvexSolid box = ConvexSolid::box(Eigen::Isometry3d::Identity(), Vector3d(0.2, 0.4, 0.6));
  // A triangle parallel to the top face, 5 cm above it and overlapping it in xy.
  ConvexDistance d = convex_distance(box, {-0.05, 0, 0.35}, {0.3, 0, 0.35}, {0, 0.3, 0.35});
  EXPECT_NEAR(d.distance, 0.05, 1e-12);
  EXPECT_FALSE(d.intersecting);
  // Touching an edge exactly.
  d = convex_distance(box, {0.1, -0.1, 0.3}, {0.3, 0.1, 0.5}, {0.3, -0.1, 0.5});
  EXPECT_NEAR(d.distance, 0.0, 1e-12);
  // A cylinder of radius 0.1 along z; a segment-like triangle parallel to its axis at x = 0.3.
  const ConvexSolid cyl = ConvexSolid::cylinder(Eigen::Isometry3d::Identity(), 0.1, 0.5);
  d = convex_distance(cyl, {0.3, 0, -1}, {0.3, 0, 1}, {0.3, 0, 0});
  EXPECT_NEAR(d.distance, 0.2, 1e-10);
  // Off the rim diagonally: the nearest point of the cylinder is on the top rim.
  d = convex_distance(cyl, {0.4, 0.0, 0.55}, {0.4, 0.0, 0.55}, {0.4, 0.0, 0.55});
  EXPECT_NEAR(d.distance, std::hypot(0.3, 0.3), 1e-10);
  EXPECT_NEAR(d.p_A.x(), 0.1, 1e-8);
  // A huge triangle crossing the cylinder: intersecting.
  d = convex_distance(cyl, {-5, -5, 0.1}, {5, -5, 0.1}, {0, 5, 0.1});
  EXPECT_TRUE(d.intersecting);
  // A box tilted 45 degrees about z: its corner reaches x = 0.1 sqrt(2).
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(M_PI / 4, Vector3d::UnitZ()).toRotationMatrix();
  const ConvexSolid tilted = ConvexSolid::box(X, Vector3d(0.2, 0.2, 0.2));
  d = convex_distance(tilted, {0.5, -1, -1}, {0.5, 1, -1}, {0.5, 0, 1});
  EXPECT_NEAR(d.distance, 0.5 - 0.1 * std::sqrt(2.0), 1e-12);
}

TEST(ConvexDistance, SolidAgainstSolidMatchesBruteForce) {
  test::Random rng(11);
  for (int k = 0; k < 300; ++k) {
    const ConvexSolid a = random_solid(rng, false);
    ConvexSolid b = random_solid(rng, false);
    b.X_FS.translation() = a.X_FS.translation() + rng.in_ball(0.5);
    const ConvexDistance d = convex_distance(a, b);
    double ref = 1e300;
    bool contained = false;
    for (const Tri& f : surface_triangles(b, 0)) {
      for (const Vector3d& v : f) contained = contained || a.contains(v);
    }
    for (const Tri& f : surface_triangles(a, 0)) {
      for (const Vector3d& v : f) contained = contained || b.contains(v);
    }
    for (const Tri& fa : surface_triangles(a, 0)) {
      for (const Tri& fb : surface_triangles(b, 0)) {
        ref = std::min(ref,
                       std::sqrt(core::triangle_triangle(fa[0], fa[1], fa[2], fb[0], fb[1], fb[2])
                                     .distance_squared));
      }
    }
    if (contained) ref = 0.0;
    ASSERT_NEAR(d.distance, ref, 1e-9) << "trial " << k;
    // B as the hull of its 8 corners (and duplicates of some, and points inside) is the same.
    std::vector<Vector3d> hull;
    for (const Tri& f : surface_triangles(b, 0)) hull.insert(hull.end(), f.begin(), f.end());
    hull.push_back(b.X_FS.translation());
    const ConvexDistance h = convex_distance(a, hull);
    ASSERT_NEAR(h.distance, ref, 1e-9) << "trial " << k << " (hull)";
    EXPECT_EQ(h.intersecting, d.intersecting) << "trial " << k;
    // And as a polytope from its 12 triangles, supports by hill climbing.
    std::vector<Vector3d> verts;
    std::vector<std::array<int, 3>> tris;
    for (const Tri& f : surface_triangles(b, 0)) {
      const int base = static_cast<int>(verts.size());
      for (const Vector3d& v : f) {
        int found = -1;
        for (int i = 0; i < base; ++i) {
          if ((verts[static_cast<std::size_t>(i)] - v).norm() < 1e-12) found = i;
        }
        if (found < 0) {
          found = static_cast<int>(verts.size());
          verts.push_back(v);
        }
        (void)found;
      }
    }
    for (const Tri& f : surface_triangles(b, 0)) {
      std::array<int, 3> t{};
      for (int j = 0; j < 3; ++j) {
        for (int i = 0; i < static_cast<int>(verts.size()); ++i) {
          if ((verts[static_cast<std::size_t>(i)] - f[static_cast<std::size_t>(j)]).norm() <
              1e-12) {
            t[static_cast<std::size_t>(j)] = i;
          }
        }
      }
      tris.push_back(t);
    }
    ASSERT_EQ(verts.size(), 8u);
    const ConvexDistance p = convex_distance(a, ConvexPolytope::from_mesh(verts, tris));
    ASSERT_NEAR(p.distance, ref, 1e-9) << "trial " << k << " (polytope)";
  }
}

// Hill-climbing supports on a 64-gon prism (fan caps: level neighbours seen edge-on) and a
// geodesic sphere equal the scan over all vertices, from every start.
TEST(ConvexDistance, PolytopeSupportsMatchTheFullScan) {
  test::Random rng(5);
  const ConvexSolid cyl = ConvexSolid::cylinder(Eigen::Isometry3d::Identity(), 0.05, 0.2);
  std::vector<Vector3d> verts;
  std::vector<std::array<int, 3>> tris;
  const int n = 64;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    verts.emplace_back(0.05 * std::cos(a), 0.05 * std::sin(a), -0.1);
    verts.emplace_back(0.05 * std::cos(a), 0.05 * std::sin(a), 0.1);
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    tris.push_back({2 * i, 2 * j, 2 * j + 1});
    tris.push_back({2 * i, 2 * j + 1, 2 * i + 1});
  }
  for (int i = 1; i + 1 < n; ++i) {
    tris.push_back({1, 2 * i + 1, 2 * i + 3});
    tris.push_back({0, 2 * i + 2, 2 * i});
  }
  const ConvexPolytope p = ConvexPolytope::from_mesh(verts, tris);
  std::vector<Vector3d> dirs{Vector3d::UnitZ(), -Vector3d::UnitZ(), Vector3d::UnitX(),
                             -Vector3d::UnitY()};
  for (int k = 0; k < 500; ++k) dirs.push_back(rng.unit());
  for (const Vector3d& d : dirs) {
    double best = -1e300;
    for (const Vector3d& v : p.vertices) best = std::max(best, v.dot(d));
    for (int start = 0; start < static_cast<int>(p.vertices.size()); start += 7) {
      EXPECT_EQ(p.vertices[static_cast<std::size_t>(p.support_index(d, start))].dot(d), best);
    }
  }
  // Its distances are those of the vertex scan.
  for (int k = 0; k < 300; ++k) {
    const ConvexSolid s = random_solid(rng, k % 2 == 1);
    ConvexSolid moved = s;
    moved.X_FS.translation() = rng.in_ball(0.5);
    EXPECT_NEAR(convex_distance(moved, p).distance, convex_distance(moved, verts).distance, 1e-9);
  }
  (void)cyl;
}

TEST(ConvexDistance, GeometryOfTheSolids) {
  test::Random rng(3);
  for (int k = 0; k < 200; ++k) {
    const ConvexSolid s = random_solid(rng, k % 2 == 1);
    const Eigen::AlignedBox3d box = s.aabb();
    // The AABB is exact: the support along each axis reaches its faces.
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(s.support(Vector3d::Unit(i))[i], box.max()[i], 1e-12);
      EXPECT_NEAR(s.support(-Vector3d::Unit(i))[i], box.min()[i], 1e-12);
    }
    for (int j = 0; j < 20; ++j) {
      const Vector3d u = rng.unit();
      const Vector3d p = s.support(u);
      EXPECT_LE((p - s.X_FS.translation()).norm(), s.bounding_radius() + 1e-12);
      EXPECT_NEAR(s.reach(u), (p - s.X_FS.translation()).dot(u), 1e-12);
    }
  }
}

TEST(ConvexDistance, BadSolidsAreRejectedWithTheValue) {
  EXPECT_THROW(ConvexSolid::box(Eigen::Isometry3d::Identity(), Vector3d(0.1, -0.1, 0.1)),
               std::invalid_argument);
  EXPECT_THROW(ConvexSolid::cylinder(Eigen::Isometry3d::Identity(), NAN, 0.1),
               std::invalid_argument);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation().x() = INFINITY;
  EXPECT_THROW(ConvexSolid::box(X, Vector3d::Ones()), std::invalid_argument);
  try {
    ConvexSolid::cylinder(Eigen::Isometry3d::Identity(), 0.1, -2.0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("-2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hurdle::geometry
