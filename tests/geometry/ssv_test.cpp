#include <limits>

#include <gmock/gmock.h>

#include "geometry/ssv.hpp"
#include "tests/geometry/test_util.hpp"

namespace hurdle::geometry {
namespace {

using Eigen::Vector3d;
using ::testing::HasSubstr;

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(Ssv, RejectsNonFiniteVerticesNamingTheVertex) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THAT(error_of([&] {
                Ssv::point({nan, 0, 0}, 0.1);
              }),
              HasSubstr("Ssv::point: vertex 0 must be finite, got [nan, 0, 0]"));
  EXPECT_THAT(error_of([&] {
                Ssv::line({0, 0, 0}, {0, inf, 0}, 0.1);
              }),
              HasSubstr("Ssv::line: vertex 1 must be finite"));
  EXPECT_THAT(error_of([&] {
                Ssv::triangle({0, 0, 0}, {1, 0, 0}, {0, 0, -nan}, 0.1);
              }),
              HasSubstr("Ssv::triangle: vertex 2 must be finite"));
}

TEST(Ssv, RejectsNegativeOrNonFiniteRadius) {
  EXPECT_THAT(error_of([] {
                Ssv::point({0, 0, 0}, -0.01);
              }),
              HasSubstr("radius must be finite and >= 0 m, got -0.01"));
  EXPECT_THAT(error_of([] {
                Ssv::line({0, 0, 0}, {1, 0, 0}, std::nan(""));
              }),
              HasSubstr("radius must be finite"));
  EXPECT_THAT(error_of([] {
                Ssv::point({0, 0, 0}, 1.0).with_radius(-1.0);
              }),
              HasSubstr("with_radius: radius must be finite"));
}

TEST(Ssv, AcceptsDegenerateCores) {
  EXPECT_NO_THROW(Ssv::line({1, 2, 3}, {1, 2, 3}, 0.1));
  EXPECT_NO_THROW(Ssv::triangle({0, 0, 0}, {1, 0, 0}, {2, 0, 0}, 0.1));
  EXPECT_NO_THROW(Ssv::triangle({0, 0, 0}, {0, 0, 0}, {0, 0, 0}, 0.0));
}

TEST(Ssv, TypeVerticesAndTransform) {
  const Ssv t = Ssv::triangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0.2);
  EXPECT_EQ(t.type(), SsvType::kTriangle);
  EXPECT_EQ(t.vertex_count(), 3);
  EXPECT_EQ(Ssv::line({0, 0, 0}, {1, 0, 0}, 0).vertex_count(), 2);
  EXPECT_EQ(Ssv::point({0, 0, 0}, 0).vertex_count(), 1);
  test::Random rnd(3);
  const Eigen::Isometry3d X = rnd.pose(2.0);
  const Ssv w = t.transformed(X);
  for (int i = 0; i < 3; ++i) EXPECT_LE((w.vertex(i) - X * t.vertex(i)).norm(), 1e-15);
  EXPECT_EQ(w.radius(), 0.2);
  EXPECT_LE((t.centroid() - Vector3d(1.0 / 3, 1.0 / 3, 0)).norm(), 1e-15);
  EXPECT_EQ(describe(Ssv::point({1, 2, 3}, 0.5)), "point-SSV [1, 2, 3] r=0.5");
}

}  // namespace
}  // namespace hurdle::geometry
