#include <cmath>
#include <limits>
#include <random>

#include <gmock/gmock.h>

#include "tests/walking/walk_util.hpp"
#include "walking/step_planner.hpp"

namespace hurdle::walking {
namespace {

using test::error_of;
using ::testing::HasSubstr;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Replays footsteps from the start and checks each against the limits independently of the
// planner's own check: relative pose in the stance frame, and sole clearance.
void expect_within_limits(const std::vector<Footstep>& steps, const StepLimits& L) {
  FootPose feet[2] = {{0.0, 0.09, 0.0}, {0.0, -0.09, 0.0}};
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const Footstep& s = steps[i];
    const FootPose& st = feet[index(other(s.swing))];
    const double c = std::cos(st.yaw), sn = std::sin(st.yaw);
    const double dx = c * (s.target.x - st.x) + sn * (s.target.y - st.y);
    const double dy = -sn * (s.target.x - st.x) + c * (s.target.y - st.y);
    const double width = s.swing == Side::kLeft ? dy : -dy;
    EXPECT_LE(dx, L.max_step_length + 1e-9) << "step " << i;
    EXPECT_GE(dx, -L.max_backward_step - 1e-9) << "step " << i;
    EXPECT_GE(width, L.min_step_width - 1e-9) << "step " << i;
    EXPECT_LE(width, L.max_step_width + 1e-9) << "step " << i;
    EXPECT_LE(std::abs(std::remainder(s.target.yaw - st.yaw, 2 * M_PI)), L.max_turn + 1e-9)
        << "step " << i;
    EXPECT_GE(separation(foot_polygon(s.target, L.foot_length, L.foot_width),
                         foot_polygon(st, L.foot_length, L.foot_width)),
              L.min_foot_clearance - 1e-9)
        << "step " << i;
    EXPECT_LE(s.step_height, L.max_step_height);
    feet[index(s.swing)] = s.target;
  }
}

// Side by side at the nominal width, same yaw, and their midpoint.
void expect_side_by_side(const StepPlanner& p, double x, double y, double yaw) {
  const FootPose &l = p.foot(Side::kLeft), &r = p.foot(Side::kRight);
  EXPECT_NEAR(l.yaw, r.yaw, 1e-12);
  EXPECT_NEAR(std::remainder(l.yaw - yaw, 2 * M_PI), 0.0, 1e-9);
  EXPECT_NEAR(std::hypot(l.x - r.x, l.y - r.y), p.limits().nominal_step_width, 1e-9);
  EXPECT_NEAR(0.5 * (l.x + r.x), x, 1e-9);
  EXPECT_NEAR(0.5 * (l.y + r.y), y, 1e-9);
}

TEST(StepPlanner, WalkAtAVelocitySplitsTheDistanceAndCloses) {
  StepPlanner p;
  const WalkCommand cmd[] = {WalkCommand::walk(2.0, 0.4)};
  const std::vector<Footstep> steps = p.plan(cmd);
  ASSERT_EQ(steps.size(), 6u);  // 5 steps of 0.4 m and the closing step
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(steps[i].swing, i % 2 ? Side::kLeft : Side::kRight);
    EXPECT_NEAR(steps[i].target.x, 0.4 * (i + 1), 1e-12);
    EXPECT_EQ(steps[i].step_time, 1.0);
    EXPECT_EQ(steps[i].step_height, 0.05);
  }
  EXPECT_EQ(steps[5].swing, Side::kLeft);
  expect_within_limits(steps, p.limits());
  expect_side_by_side(p, 2.0, 0.0, 0.0);
}

TEST(StepPlanner, LongDistancesAreSplitIntoEqualStepsWithinTheLimit) {
  StepPlanner p;
  const WalkCommand cmd[] = {WalkCommand::walk_steps(3.0, 0.45)};
  const std::vector<Footstep> steps = p.plan(cmd);
  ASSERT_EQ(steps.size(), 8u);  // ceil(3.0 / 0.45) = 7 steps of 0.4286 m, closing
  EXPECT_NEAR(steps[0].target.x, 3.0 / 7, 1e-12);
  expect_within_limits(steps, p.limits());
  expect_side_by_side(p, 3.0, 0.0, 0.0);
}

TEST(StepPlanner, TurnsOnTheSpotLeadingWithTheTurningSide) {
  StepPlanner p;
  const WalkCommand cmd[] = {WalkCommand::turn(M_PI / 2)};
  const std::vector<Footstep> steps = p.plan(cmd);
  ASSERT_EQ(steps.size(), 11u);  // 5 pairs of 0.314 rad, then the lead foot realigns
  EXPECT_EQ(steps[0].swing, Side::kLeft);
  expect_within_limits(steps, p.limits());
  expect_side_by_side(p, 0.0, 0.0, M_PI / 2);
  StepPlanner q;
  const WalkCommand right[] = {WalkCommand::turn(-0.3)};
  const std::vector<Footstep> r = q.plan(right);
  EXPECT_EQ(r[0].swing, Side::kRight);
  expect_side_by_side(q, 0.0, 0.0, -0.3);
}

TEST(StepPlanner, SideStepsOpenWithTheLeadingFoot) {
  StepPlanner p;
  const WalkCommand cmd[] = {WalkCommand::side(0.4)};
  const std::vector<Footstep> steps = p.plan(cmd);
  ASSERT_EQ(steps.size(), 6u);  // 3 pairs of 0.1333 m
  EXPECT_EQ(steps[0].swing, Side::kLeft);
  EXPECT_EQ(steps[1].swing, Side::kRight);
  expect_within_limits(steps, p.limits());
  expect_side_by_side(p, 0.0, 0.4, 0.0);
}

// Seeded random command sequences: every footstep within the limits, the walk ends side by side.
TEST(StepPlanner, RandomCommandSequencesStayWithinTheLimits) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    StepPlanner p;
    std::vector<WalkCommand> cmds;
    const int n = 1 + static_cast<int>(u(rng) * 5);
    for (int i = 0; i < n; ++i) {
      const double r = u(rng);
      if (r < 0.4) {
        cmds.push_back(WalkCommand::walk(3.0 * u(rng), 0.05 + 0.4 * u(rng)));
      } else if (r < 0.6) {
        cmds.push_back(WalkCommand::walk_steps(2.0 * u(rng), 0.05 + 0.4 * u(rng)));
      } else if (r < 0.8) {
        cmds.push_back(WalkCommand::turn(4.0 * (u(rng) - 0.5)));
      } else if (r < 0.95) {
        cmds.push_back(WalkCommand::side(u(rng) - 0.5));
      } else {
        cmds.push_back(WalkCommand::stop());
      }
      cmds.back().step_height = 0.25 * u(rng);
    }
    const std::vector<Footstep> steps = p.plan(cmds);
    expect_within_limits(steps, p.limits());
    const FootPose &l = p.foot(Side::kLeft), &r = p.foot(Side::kRight);
    EXPECT_NEAR(std::hypot(l.x - r.x, l.y - r.y), 0.18, 1e-9) << "trial " << trial;
    EXPECT_NEAR(std::remainder(l.yaw - r.yaw, 2 * M_PI), 0.0, 1e-9) << "trial " << trial;
  }
}

TEST(StepPlanner, UnreachableCommandsThrowNamingTheValue) {
  StepPlanner p;
  EXPECT_THAT(error_of([&] { p.add(WalkCommand::walk(2.0, 0.6)); }),
              HasSubstr("WalkCommand walk: step length must be at most 0.45 m (max_step_length), "
                        "got 0.6 m (velocity 0.6 m/s x step time 1 s)"));
  EXPECT_THAT(error_of([&] { p.add(WalkCommand::walk_steps(2.0, 0.5)); }),
              HasSubstr("step length must be at most 0.45 m (max_step_length), got 0.5 m"));
  WalkCommand high = WalkCommand::walk(1.0, 0.3);
  high.step_height = 0.3;
  EXPECT_THAT(error_of([&] { p.add(high); }),
              HasSubstr("WalkCommand walk: step height must be in [0, 0.25] m, got 0.3"));
  WalkCommand negative_time = WalkCommand::walk(1.0, 0.3);
  negative_time.step_time = -1.0;
  EXPECT_THAT(error_of([&] { p.add(negative_time); }),
              HasSubstr("step time must be in [0.5, 3] s, got -1"));
  EXPECT_THAT(error_of([&] { p.add(WalkCommand::walk(kNan, 0.3)); }),
              HasSubstr("WalkCommand walk: distance must be in [0, 10000] m, got nan"));
  EXPECT_THAT(error_of([&] { p.add(WalkCommand::walk(-1.0, 0.3)); }),
              HasSubstr("distance must be in [0, 10000] m, got -1"));
  EXPECT_THAT(error_of([&] { p.add(WalkCommand::walk(1.0, kInf)); }),
              HasSubstr("velocity must be in [0, 1000] m/s, got inf"));
  EXPECT_THAT(error_of([&] { p.add(WalkCommand::walk(1.0, 0.0)); }),
              HasSubstr("expected a velocity or a step length > 0"));
  EXPECT_THAT(error_of([&] { p.add(WalkCommand::turn(kNan)); }),
              HasSubstr("WalkCommand turn: angle must be in [-100, 100] rad, got nan"));
  EXPECT_THAT(error_of([&] { p.add(WalkCommand::side(-kInf)); }),
              HasSubstr("WalkCommand side: distance must be in [-1000, 1000] m, got -inf"));
  // Nothing bad was queued.
  EXPECT_FALSE(p.next().has_value());
}

TEST(StepPlanner, FootstepCheckNamesWhatIsOutOfRange) {
  const StepLimits L;
  const FootPose stance{0.0, 0.09, 0.0};
  auto step = [](double x, double y, double yaw, double h = 0.05, double t = 1.0) {
    return Footstep{Side::kRight, {x, y, yaw}, h, t};
  };
  auto check = [&](const Footstep& s) {
    return error_of([&] { StepPlanner::check(L, s, stance, "test"); });
  };
  EXPECT_EQ(check(step(0.3, -0.09, 0.0)), "(no exception)");
  EXPECT_THAT(check(step(0.6, -0.09, 0.0)),
              HasSubstr("test: step length (forward, in the stance foot's frame) must be in [-0.2, "
                        "0.45] m, got 0.6"));
  EXPECT_THAT(
      check(step(0.3, -0.40, 0.0)),
      HasSubstr("step width (between the sole centres) must be in [0.16, 0.36] m, got 0.49"));
  EXPECT_THAT(check(step(0.3, 0.20, 0.0)), HasSubstr("step width"));  // crossing over
  EXPECT_THAT(
      check(step(0.3, -0.09, 0.5)),
      HasSubstr("turn (yaw relative to the stance foot) must be in [-0.35, 0.35] rad, got 0.5"));
  EXPECT_THAT(check(step(0.3, -0.09, 0.0, 0.26)),
              HasSubstr("step height must be in [0, 0.25] m, got 0.26"));
  EXPECT_THAT(check(step(0.3, -0.09, 0.0, 0.05, 0.1)),
              HasSubstr("step time must be in [0.5, 3] s, got 0.1"));
  EXPECT_THAT(check(step(kNan, -0.09, 0.0)), HasSubstr("target x must be finite, got nan"));
  // Soles too close: a turned foot whose heel reaches the stance foot.
  EXPECT_THAT(check(step(0.0, -0.09 + 0.005, -0.35)),
              HasSubstr("the soles must be at least 0.01 m apart"));
}

TEST(StepLimits, ValidateNamesTheLimit) {
  auto with = [](auto edit) {
    StepLimits L;
    edit(L);
    return error_of([&] { StepPlanner p(L); });
  };
  EXPECT_THAT(with([](StepLimits& L) { L.max_step_length = kNan; }),
              HasSubstr("StepLimits: max_step_length [m] must be in [0, 2], got nan"));
  EXPECT_THAT(with([](StepLimits& L) { L.min_step_width = 0.1; }),
              HasSubstr("min_step_width [m] must be in [0.15, 2], got 0.1"));
  EXPECT_THAT(with([](StepLimits& L) { L.step_height = 0.3; }),
              HasSubstr("step_height [m] must be in [0, 0.25], got 0.3"));
  EXPECT_THAT(with([](StepLimits& L) { L.step_time = -1; }), HasSubstr("step_time [s]"));
  EXPECT_THAT(error_of([] {
                StepPlanner p({}, {0, 0.5, 0}, {0, -0.09, 0});
              }),
              HasSubstr("the starting stance: step width (between the sole centres) must be in "
                        "[0.16, 0.36] m, got 0.59"));
}

// Planned footsteps, any shape, go through the pattern generator without NaN.
TEST(StepPlanner, PlansFeedTheGenerator) {
  const std::vector<Footstep> steps = test::footsteps(
      {WalkCommand::side(0.2), WalkCommand::turn(-1.0), WalkCommand::walk(0.5, 0.25)});
  WalkingPatternGenerator g;
  test::plan_all(g, steps);
  for (const TaskSample& s : g.samples()) ASSERT_TRUE(s.p_WCm.allFinite() && s.zmp.allFinite());
}

}  // namespace
}  // namespace hurdle::walking
