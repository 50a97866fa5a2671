#include <cmath>
#include <limits>
#include <random>

#include <gmock/gmock.h>

#include "tests/walking/walk_util.hpp"
#include "walking/swing_trajectory.hpp"

namespace hurdle::walking {
namespace {

using test::error_of;
using ::testing::HasSubstr;

Vector6d pose(double x, double y, double z, double yaw) {
  Vector6d w;
  w << x, y, z, 0.0, 0.0, yaw;
  return w;
}

// Boundary conditions, interpolation, C2 continuity at the supporting points and derivatives
// against central differences for one trajectory.
void expect_well_formed(const SwingTrajectory& t, const char* label) {
  const SwingSupportPoints& p = t.points();
  const double T = p.duration;
  Vector6d w, dw, ddw;
  t.evaluate(0.0, &w, &dw, &ddw);
  EXPECT_LT((w - p.w.front()).norm(), 1e-12) << label;
  EXPECT_LT(dw.norm(), 1e-12) << label;
  EXPECT_LT(ddw.norm(), 1e-12) << label;
  t.evaluate(T, &w, &dw, &ddw);
  EXPECT_LT((w - p.w.back()).norm(), 1e-12) << label;
  EXPECT_LT(dw.norm(), 1e-12) << label;
  EXPECT_LT(ddw.norm(), 1e-9) << label;
  for (std::size_t i = 1; i + 1 < p.s.size(); ++i) {
    const double ti = p.s[i] * T, e = 1e-10;
    Vector6d wl, dl, al, wr, dr, ar;
    t.evaluate(ti - e, &wl, &dl, &al);
    t.evaluate(ti + e, &wr, &dr, &ar);
    t.evaluate(ti, &w, nullptr, nullptr);
    EXPECT_LT((w - p.w[i]).norm(), 1e-12) << label << " point " << i;
    // Evaluated 1e-10 s either side: differences of e times the acceleration (jerk) are expected.
    EXPECT_LT((dl - dr).norm(), 1e-7 + 4 * e * (al.norm() + ar.norm()))
        << label << " velocity jump at point " << i;
    EXPECT_LT((al - ar).norm(), 1e-5 * (1 + al.norm())) << label << " acceleration jump at " << i;
  }
  const double h = 1e-5;
  for (int k = 1; k < 100; ++k) {
    const double tau = T * k / 100.0;
    bool near_knot = false;  // the jerk may jump at a supporting point: difference within segments
    for (double sk : p.s) near_knot = near_knot || std::abs(tau - sk * T) < 3 * h;
    if (near_knot) continue;
    Vector6d wp, wm, dp, dm;
    t.evaluate(tau + h, &wp, &dp, nullptr);
    t.evaluate(tau - h, &wm, &dm, nullptr);
    t.evaluate(tau, &w, &dw, &ddw);
    EXPECT_LT((dw - (wp - wm) / (2 * h)).norm(), 1e-4 * (1 + dw.norm())) << label << " t " << tau;
    EXPECT_LT((ddw - (dp - dm) / (2 * h)).norm(), 1e-3 * (1 + ddw.norm())) << label << " t " << tau;
  }
}

TEST(SwingTrajectory, DefaultSwingIsWellFormedAndReachesTheStepHeight) {
  const SwingTrajectory t(
      make_swing_points(pose(0, -0.09, 0, 0), pose(0.6, -0.09, 0, 0.3), 0.05, 0.8));
  expect_well_formed(t, "default");
  EXPECT_FALSE(t.z_shape_preserving());
  EXPECT_FALSE(t.z_fallback());
  double top = 0;
  for (int k = 0; k <= 800; ++k) {
    Vector6d w;
    t.evaluate(0.001 * k, &w, nullptr, nullptr);
    top = std::max(top, w(2));
    EXPECT_GE(w(2), 0.0);
  }
  EXPECT_NEAR(top, 0.05, 1e-3);
  ASSERT_EQ(t.points().s.size(), 5u);
  EXPECT_EQ(t.points().s[1], 0.15);
  EXPECT_EQ(t.points().s[2], 0.5);
  EXPECT_EQ(t.points().s[3], 0.85);
}

TEST(SwingTrajectory, YawGoesTheShorterWay) {
  const SwingTrajectory t(make_swing_points(pose(0, 0, 0, 3.0), pose(0.2, 0, 0, -3.0), 0.05, 0.8));
  Vector6d w;
  t.evaluate(0.8, &w, nullptr, nullptr);
  EXPECT_NEAR(w(5), 2 * M_PI - 3.0, 1e-12);
}

// SSTA's edits: raise the points to an obstacle's height, shift them sideways. The trajectory
// passes through them, stays well formed and does not overshoot far.
TEST(SwingTrajectory, EditedSupportingPointsAreFollowed) {
  SwingSupportPoints p = make_swing_points(pose(0, -0.09, 0, 0), pose(0.6, -0.09, 0, 0), 0.05, 0.8);
  for (std::size_t i = 1; i + 1 < p.w.size(); ++i) {
    p.w[i](2) = 0.161;
    p.w[i](1) -= 0.038;
  }
  const SwingTrajectory t(p);
  expect_well_formed(t, "raised and shifted");
  double top = 0, lowest = 1;
  for (int k = 0; k <= 800; ++k) {
    Vector6d w;
    t.evaluate(0.001 * k, &w, nullptr, nullptr);
    top = std::max(top, w(2));
    lowest = std::min(lowest, w(2));
  }
  EXPECT_LT(top, 0.161 * 1.05);
  EXPECT_GE(lowest, 0.0);
}

// Seeded random supporting points, hostile ones included (points at the floor, steep jumps,
// uneven spacing): z never goes below the floor, and every trajectory is well formed.
TEST(SwingTrajectory, RandomSupportingPointsNeverGoBelowTheFloor) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int fallbacks = 0, shape = 0;
  for (int trial = 0; trial < 400; ++trial) {
    SwingSupportPoints p;
    p.duration = 0.3 + u(rng);
    const int interior = 1 + static_cast<int>(u(rng) * 5);
    p.s = {0.0};
    for (int i = 0; i < interior; ++i) p.s.push_back(0.0);
    for (int i = 1; i <= interior; ++i) p.s[i] = u(rng);
    std::sort(p.s.begin() + 1, p.s.end());
    p.s.push_back(1.0);
    bool distinct = true;
    for (std::size_t i = 1; i < p.s.size(); ++i) distinct = distinct && p.s[i] - p.s[i - 1] > 0.02;
    if (!distinct) continue;
    for (std::size_t i = 0; i < p.s.size(); ++i) {
      const bool end = i == 0 || i + 1 == p.s.size();
      Vector6d w;
      w << u(rng), u(rng) - 0.5, end ? 0.0 : (u(rng) < 0.3 ? 0.0 : 0.3 * u(rng)),
          0.2 * (u(rng) - 0.5), 0.2 * (u(rng) - 0.5), u(rng) - 0.5;
      p.w.push_back(w);
    }
    const SwingTrajectory t(p);
    fallbacks += t.z_fallback();
    shape += t.z_shape_preserving();
    for (int k = 0; k <= 1000; ++k) {
      Vector6d w;
      t.evaluate(p.duration * k / 1000.0, &w, nullptr, nullptr);
      ASSERT_GE(w(2), -1e-12) << "trial " << trial;
      ASSERT_TRUE(w.allFinite());
    }
    if (trial % 20 == 0) expect_well_formed(t, "random");
  }
  std::printf("random swings: %d shape-preserving z, %d rest-to-rest fallbacks\n", shape,
              fallbacks);
}

TEST(SwingTrajectory, BadSupportingPointsThrowNamingTheValue) {
  SwingSupportPoints p = make_swing_points(pose(0, 0, 0, 0), pose(0.3, 0, 0, 0), 0.05, 0.8);
  auto with = [&](auto edit) {
    SwingSupportPoints q = p;
    edit(q);
    return error_of([&] { SwingTrajectory t(q); });
  };
  EXPECT_THAT(with([](SwingSupportPoints& q) { q.duration = -1; }),
              HasSubstr("duration must be finite and > 0 s, got -1"));
  EXPECT_THAT(with([](SwingSupportPoints& q) { q.s[2] = 0.1; }),
              HasSubstr("times must increase strictly, got s[1] = 0.15, s[2] = 0.1"));
  EXPECT_THAT(with([](SwingSupportPoints& q) { q.s.back() = 0.9; }),
              HasSubstr("times must run from 0 (lift-off) to 1 (touch-down), got 0 .. 0.9"));
  EXPECT_THAT(
      with([](SwingSupportPoints& q) { q.w[3](0) = std::numeric_limits<double>::infinity(); }),
      HasSubstr("point 3 must be finite"));
  EXPECT_THAT(with([](SwingSupportPoints& q) { q.w.pop_back(); }),
              HasSubstr("expected 2..16 times and as many poses, got 5 times and 4 poses"));
  EXPECT_THAT(with([](SwingSupportPoints& q) { q.w[2](2) = -0.02; }),
              HasSubstr("point 2 must be on or above the floor z = 0 m, got z = -0.02"));
  EXPECT_THAT(error_of([] { make_swing_points(pose(0, 0, 0, 0), pose(0.3, 0, 0, 0), -0.1, 0.8); }),
              HasSubstr("step_height [m] must be in [0, 10], got -0.1"));
}

}  // namespace
}  // namespace hurdle::walking
