// FCL as an independent peer: its dedicated sphere-sphere, sphere-capsule and capsule-capsule
// routines against ours on random separated cases.

#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/detail/primitive_shape_algorithm/capsule_capsule.h>
#include <fcl/narrowphase/detail/primitive_shape_algorithm/sphere_capsule.h>
#include <fcl/narrowphase/detail/primitive_shape_algorithm/sphere_sphere.h>
#include <fcl/narrowphase/detail/primitive_shape_algorithm/triangle_distance.h>

#include "geometry/distance.hpp"
#include "tests/geometry/test_util.hpp"

namespace hurdle::geometry {
namespace {

using Eigen::Vector3d;

fcl::Transform3d at(const Vector3d& p) {
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.translation() = p;
  return X;
}

// FCL's capsule: centred on its frame, along its z axis.
fcl::Transform3d capsule_pose(const Ssv& s) {
  const Vector3d d = s.vertex(1) - s.vertex(0);
  fcl::Transform3d X = at(0.5 * (s.vertex(0) + s.vertex(1)));
  X.linear() = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), d).toRotationMatrix();
  return X;
}

Ssv random_line(test::Random& rnd, const Vector3d& c) {
  return Ssv::line(c + rnd.in_ball(1.0), c + rnd.in_ball(1.0), rnd.uniform(0.001, 0.3));
}

constexpr int kCases = 5000;
constexpr double kTol = 1e-9;

TEST(FclPeer, SphereSphere) {
  test::Random rnd(101);
  int compared = 0;
  for (int k = 0; k < kCases; ++k) {
    const Ssv a = Ssv::point(rnd.in_ball(5.0), rnd.uniform(0.001, 0.5));
    const Ssv b =
        Ssv::point(a.vertex(0) + rnd.unit() * rnd.uniform(0.0, 2.0), rnd.uniform(0.001, 0.5));
    const SsvDistance ours = distance(a, b);
    double dist;
    Vector3d p1, p2;
    if (!fcl::detail::sphereSphereDistance(fcl::Sphered(a.radius()), at(a.vertex(0)),
                                           fcl::Sphered(b.radius()), at(b.vertex(0)), &dist, &p1,
                                           &p2)) {
      EXPECT_LE(ours.distance, kTol);  // FCL reports no distance when they overlap
      continue;
    }
    ASSERT_NEAR(ours.distance, dist, kTol);
    ASSERT_LE((ours.p_surface_A - p1).norm(), kTol);
    ASSERT_LE((ours.p_surface_B - p2).norm(), kTol);
    ++compared;
  }
  EXPECT_GT(compared, kCases / 2);
}

TEST(FclPeer, SphereCapsule) {
  test::Random rnd(102);
  int compared = 0;
  for (int k = 0; k < kCases; ++k) {
    const Ssv b = random_line(rnd, rnd.in_ball(5.0));
    const Ssv a = Ssv::point(b.vertex(0) + rnd.in_ball(2.0), rnd.uniform(0.001, 0.5));
    const SsvDistance ours = distance(a, b);
    double dist;
    Vector3d p1, p2;
    const fcl::Capsuled cap(b.radius(), (b.vertex(1) - b.vertex(0)).norm());
    if (!fcl::detail::sphereCapsuleDistance(fcl::Sphered(a.radius()), at(a.vertex(0)), cap,
                                            capsule_pose(b), &dist, &p1, &p2)) {
      EXPECT_LE(ours.distance, kTol);
      continue;
    }
    ASSERT_NEAR(ours.distance, dist, kTol) << describe(a) << " vs " << describe(b);
    ++compared;
  }
  EXPECT_GT(compared, kCases / 2);
}

TEST(FclPeer, CapsuleCapsule) {
  test::Random rnd(103);
  for (int k = 0; k < kCases; ++k) {
    const Ssv a = random_line(rnd, rnd.in_ball(5.0));
    const Ssv b = random_line(rnd, a.vertex(0) + rnd.in_ball(1.5));
    const SsvDistance ours = distance(a, b);
    double dist;
    Vector3d p1, p2;
    fcl::detail::capsuleCapsuleDistance(
        fcl::Capsuled(a.radius(), (a.vertex(1) - a.vertex(0)).norm()), capsule_pose(a),
        fcl::Capsuled(b.radius(), (b.vertex(1) - b.vertex(0)).norm()), capsule_pose(b), &dist, &p1,
        &p2);
    // FCL's capsule routine also reports penetration (negative distance).
    ASSERT_NEAR(ours.distance, dist, kTol) << describe(a) << " vs " << describe(b);
    if (ours.core_distance > 1e-6) {
      ASSERT_LE((ours.p_surface_A - p1).norm(), 1e-8);
      ASSERT_LE((ours.p_surface_B - p2).norm(), 1e-8);
    }
  }
}

// FCL's triangle-triangle routine (PQP's TriDist) on random triangles, separated or not.
TEST(FclPeer, TriangleTriangle) {
  test::Random rnd(104);
  for (int k = 0; k < kCases; ++k) {
    const Vector3d c = rnd.in_ball(5.0);
    const Vector3d t1[3] = {c + rnd.in_ball(1.0), c + rnd.in_ball(1.0), c + rnd.in_ball(1.0)};
    const Vector3d d = c + rnd.in_ball(2.0);
    const Vector3d t2[3] = {d + rnd.in_ball(1.0), d + rnd.in_ball(1.0), d + rnd.in_ball(1.0)};
    Vector3d p, q;
    const double theirs = fcl::detail::TriangleDistance<double>::triDistance(t1, t2, p, q);
    const SsvDistance ours =
        distance(Ssv::triangle(t1[0], t1[1], t1[2], 0.0), Ssv::triangle(t2[0], t2[1], t2[2], 0.0));
    ASSERT_NEAR(ours.core_distance, theirs, kTol) << k;
  }
}

}  // namespace
}  // namespace hurdle::geometry
