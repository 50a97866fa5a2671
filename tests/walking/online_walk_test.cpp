// OnlineWalk, the walk whose future changes while it walks: with every obstacle known from the
// start it walks exactly as run_obstacle_walk; an obstacle that becomes known early enough gets
// the decision it would have had from the start; one that becomes known too late stops the
// robot safely or is avoided; a steady cycle allocates nothing.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <tuple>

#include "tests/walking/walk_util.hpp"
#include "walking/online_walk.hpp"
#include "walking/walk.hpp"

namespace hurdle::walking {
namespace {

using geometry::Ssv;

// The paper's Experiment 1 model (Hildebrandt et al., real-time 3D collision avoidance for Lola:
// a line-SSV of radius 10 cm, axis 7 cm above the floor), placed as the built-in scene exp1 does
// but at x.
Obstacle exp1_model(double x) {
  return {1, {Ssv::line({x, -0.217 - 0.175, 0.07}, {x, -0.217 + 0.175, 0.07}, 0.10)}};
}

WalkOptions options() {
  WalkOptions o;
  o.controller = rca_controller_options();
  o.avoidance = Avoidance::kBoth;
  return o;
}

// Walks to the end; `at` (if >= 0) is when `obstacles` become known (before that: none).
WalkLog walk_online(double distance, const std::vector<Obstacle>& obstacles, double at) {
  OnlineWalk walk(test::lola(), test::lola_collision(), distance, 0.3, options());
  bool told = false;
  while (true) {
    if (!told && walk.time() >= at - 1e-9) {
      walk.set_obstacles(obstacles);
      told = true;
    }
    if (!walk.step()) break;
  }
  return walk.finish();
}

// The footstep whose swing the last cycle ran (-1 in a double support or before the first).
int current_swing(const OnlineWalk& walk) { return walk.swinging() ? walk.current_step() : -1; }

void expect_finite(const WalkLog& log) {
  for (const RobotState& s : log.states) ASSERT_TRUE(s.q.allFinite());
  for (const WalkSample& w : log.samples) {
    ASSERT_TRUE(w.achieved.p_WCm.allFinite()) << w.t;
    ASSERT_TRUE(w.modified.X_WF[0].matrix().allFinite()) << w.t;
    ASSERT_TRUE(w.modified.X_WF[1].matrix().allFinite()) << w.t;
  }
}

// After an environment change that must take committed footsteps back: the last re-plan was
// adopted and withdrew some; the walk then runs to its end and completes.
WalkLog expect_taken_back_then_finish(OnlineWalk& walk) {
  EXPECT_FALSE(walk.replans().empty());
  if (!walk.replans().empty()) {
    EXPECT_TRUE(walk.replans().back().adopted) << walk.replans().back().conflict;
    EXPECT_GT(walk.replans().back().withdrawn, 0);
  }
  while (walk.step()) {
  }
  WalkLog log = walk.finish();
  EXPECT_TRUE(log.report.completed) << log.report.stop_reason;
  return log;
}

TEST(OnlineWalk, ObstaclesKnownFromTheStartWalkAsRunObstacleWalk) {
  const std::vector<Obstacle> obstacles{exp1_model(1.2)};
  const WalkLog expected =
      run_obstacle_walk(test::lola(), test::lola_collision(), 2.3, 0.3, obstacles, options());
  const WalkLog online = walk_online(2.3, obstacles, 0.0);
  ASSERT_EQ(online.footsteps.size(), expected.footsteps.size());
  for (std::size_t i = 0; i < expected.footsteps.size(); ++i) {
    const Footstep &a = online.footsteps[i], &b = expected.footsteps[i];
    EXPECT_EQ(a.swing, b.swing) << i;
    EXPECT_EQ(a.target.x, b.target.x) << i;
    EXPECT_EQ(a.target.y, b.target.y) << i;
    EXPECT_EQ(a.step_height, b.step_height) << i;
    EXPECT_EQ(a.step_time, b.step_time) << i;
    EXPECT_EQ(online.edits[i].mode, expected.edits[i].mode) << i;
  }
  ASSERT_EQ(online.samples.size(), expected.samples.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < expected.samples.size(); ++k) {
    for (int f = 0; f < 2; ++f) {
      worst = std::max(worst, (online.samples[k].achieved.X_WF[f].translation() -
                               expected.samples[k].achieved.X_WF[f].translation())
                                  .norm());
    }
  }
  EXPECT_LT(worst, 1e-9);
  ASSERT_EQ(online.obstacles.size(), expected.obstacles.size());
  EXPECT_EQ(online.obstacles[0].decision, expected.obstacles[0].decision);
  EXPECT_EQ(online.obstacles[0].swing, expected.obstacles[0].swing);
  EXPECT_TRUE(online.report.completed) << online.report.stop_reason;
  EXPECT_EQ(online.report.ssv_contact_cycles, 0);
  EXPECT_EQ(online.report.replans, 1);
  expect_finite(online);
}

TEST(OnlineWalk, AnObstacleSeenAtOneSecondIsDecidedAsIfKnownFromTheStart) {
  const std::vector<Obstacle> obstacles{exp1_model(2.6)};
  const WalkLog known = walk_online(3.6, obstacles, 0.0);
  const WalkLog late = walk_online(3.6, obstacles, 1.0);
  ASSERT_EQ(known.obstacles.size(), 1u);
  ASSERT_EQ(late.obstacles.size(), 1u);
  EXPECT_EQ(late.obstacles[0].decision, known.obstacles[0].decision);
  EXPECT_EQ(late.obstacles[0].swing, known.obstacles[0].swing);
  EXPECT_EQ(late.obstacles[0].decision, ObstacleDecision::kOvercome);
  EXPECT_TRUE(late.report.completed) << late.report.stop_reason;
  EXPECT_TRUE(late.report.reached_goal) << late.report.ssta_stop_reason;
  EXPECT_EQ(late.report.ssv_contact_cycles, 0);
  // The re-plan fits the paper's budget of 10 control cycles.
  EXPECT_EQ(late.report.replans, 1);
  EXPECT_LT(late.report.replan_time_max_ms, 20.0);
  // The robot ends past the obstacle.
  EXPECT_GT(late.samples.back().achieved.X_WF[0].translation().x(), 2.9);
  expect_finite(late);
}

TEST(OnlineWalk, AnObstacleRightInFrontOfTheSwingUnderWayStopsTheRobotSafely) {
  // As footstep 3's swing begins an obstacle becomes known whose model starts 1.1 cm in
  // front of that swing's toes at touch-down: the swing under way cannot be taken back and leaves
  // no room to stand before the obstacle or to step over it; SSTA stops the robot there (feet
  // closed), RCA guarding the swings.
  OnlineWalk walk(test::lola(), test::lola_collision(), 3.0, 0.3, options());
  while (current_swing(walk) != 3) ASSERT_TRUE(walk.step());
  const double lead = walk.committed()[3].target.x;
  walk.set_obstacles({exp1_model(lead + 0.11 + 0.011 + 0.10)});
  while (walk.step()) {
  }
  const WalkLog log = walk.finish();
  EXPECT_FALSE(log.report.reached_goal);
  EXPECT_THAT(log.report.ssta_stop_reason, ::testing::HasSubstr("obstacle 1"));
  EXPECT_TRUE(log.report.completed) << log.report.stop_reason;
  EXPECT_EQ(log.report.ssv_contact_cycles, 0) << "min " << log.report.ssv_min_clearance_m;
  for (const WalkSample& w : log.samples) {
    ASSERT_LT(w.achieved.X_WF[0].translation().x(), lead + 1e-3);
    ASSERT_LT(w.achieved.X_WF[1].translation().x(), lead + 1e-3);
  }
  expect_finite(log);
}

// A wall too large to pass whose model changes every 0.1 s (a tracker refitting it frame by
// frame): every change re-plans, yet the robot stops in front of it after its wait steps
// instead of marking time for as long as the model keeps changing.
TEST(OnlineWalk, AModelThatKeepsChangingInFrontOfAStoppedRobotStillEndsTheWalk) {
  OnlineWalkOptions online;
  online.wait_steps = 2;
  OnlineWalk walk(test::lola(), test::lola_collision(), 3.0, 0.3, options(), online);
  int changes = 0;
  double next_change = 0.0;
  while (walk.time() < 120.0) {
    if (walk.time() >= next_change) {
      const double jitter = 0.002 * (changes++ % 3);  // 0, 2 and 4 mm
      walk.set_obstacles(
          {{1, {Ssv::line({1.6 + jitter, -0.8, 0.3}, {1.6 + jitter, 0.8, 0.3}, 0.3 + jitter)}}});
      next_change += 0.1;
    }
    if (!walk.step()) break;
  }
  const double ended = walk.time();
  const WalkLog log = walk.finish();
  EXPECT_LT(ended, 30.0) << "marked time through " << changes << " model changes";
  EXPECT_GT(changes, 20);
  EXPECT_FALSE(log.report.reached_goal);
  EXPECT_THAT(log.report.ssta_stop_reason, ::testing::HasSubstr("obstacle 1"));
  EXPECT_EQ(log.report.ssv_contact_cycles, 0) << "min " << log.report.ssv_min_clearance_m;
  expect_finite(log);
}

// A wall too high to pass, the robot marking time in front of it (wait_steps): when its model
// then comes 6 cm nearer, the feet stand inside its margin and the robot stops marking time
// (a foot lifted there has its shank over the model); without the change it marks all its
// waiting steps. Neither touches the model. (A model that comes nearer while the approach's
// footsteps are still unbegun takes them back instead: the test after this one.)
TEST(OnlineWalk, FeetInsideAModelThatCameNearerDoNotMarkTime) {
  const auto wall = [](double x) {
    return Obstacle{1, {Ssv::line({x, -0.8, 0.25}, {x, 0.8, 0.25}, 0.25)}};
  };
  const auto walk_with = [&](bool nearer) {
    OnlineWalkOptions online;
    online.wait_steps = 8;
    OnlineWalk walk(test::lola(), test::lola_collision(), 3.0, 0.3, options(), online);
    walk.set_obstacles({wall(1.8)});
    const std::size_t planned = walk.pending().size() + walk.committed().size();
    bool moved = false;
    std::size_t at_change = 0;
    while (walk.time() < 60.0) {
      // Once the approach is walked (six footsteps of 1 s from t = 0; none of them left to
      // take back) and the robot marks time: the model comes nearer.
      if (nearer && !moved && walk.time() >= 7.5 && !walk.swinging()) {
        walk.set_obstacles({wall(1.74)});
        moved = true;
        at_change = walk.committed().size();
      }
      if (!walk.step()) break;
    }
    WalkLog log = walk.finish();
    return std::make_tuple(std::move(log), planned, at_change);
  };
  const auto [kept, planned, unused] = walk_with(false);
  const auto [nearer, planned2, at_change] = walk_with(true);
  EXPECT_EQ(kept.footsteps.size(), planned + 8);  // eight steps in place
  ASSERT_GT(at_change, planned);  // the model came nearer while the robot marked time
  EXPECT_LT(nearer.footsteps.size(), kept.footsteps.size());
  EXPECT_LE(nearer.footsteps.size(), at_change + 1);  // at most the step under way then
  for (const WalkLog* log : {&kept, &nearer}) {
    EXPECT_TRUE(log->report.completed) << log->report.stop_reason;
    EXPECT_FALSE(log->report.reached_goal);
    EXPECT_EQ(log->report.ssv_contact_cycles, 0) << "min " << log->report.ssv_min_clearance_m;
    expect_finite(*log);
  }
}

// A board across the path too high to pass whose model's top comes down by 2 cm every 0.5 s
// from 0.50 m to 0.30 m as the robot reaches it (a tracker's refits of a tall obstacle): every
// change moves SSTA's stop 0.7 cm nearer the board (the legs' lean over a lower top). Once the
// legs stand within RCA's activation distance of the model, the robot takes no more steps up to
// it: each such step swung with RCA pushing it away from the model (the perception suite's
// seeds 54 and 65 inched up to a 0.5 m model until a swing ankle's flexion reached its
// hardware limit). It stands, and the walk completes. (Before, here: the feet stepped on after
// the legs had come within 8 cm of the model.)
TEST(OnlineWalk, LegsNearTheModelOfAnObstacleTooLargeToPassTakeNoMoreStepsUpToIt) {
  // A board across the path, its front face at x = 1.7 m, `top` high: two triangle-SSVs of
  // radius 2 cm.
  const auto board = [](double top) {
    const double r = 0.02, c = 1.7 + r;
    return Obstacle{1,
                    {Ssv::triangle({c, -0.8, r}, {c, 0.8, r}, {c, 0.8, top - r}, r),
                     Ssv::triangle({c, -0.8, r}, {c, 0.8, top - r}, {c, -0.8, top - r}, r)}};
  };
  OnlineWalkOptions online;
  online.wait_steps = 4;  // as the closed loop
  OnlineWalk walk(test::lola(), test::lola_collision(), 3.0, 0.3, options(), online);
  double top = 0.50;
  walk.set_obstacles({board(top)});
  double next_change = 6.0, near_since = -1.0;
  std::array<double, 2> feet_then{0.0, 0.0};
  while (walk.time() < 40.0) {
    if (walk.time() >= next_change && top > 0.30) {
      top -= 0.02;
      walk.set_obstacles({board(top)});
      next_change += 0.5;
    }
    if (!walk.step()) break;
  }
  int withdrawals = 0;
  for (const ReplanRecord& r : walk.replans()) withdrawals += r.withdrawn > 0;
  const WalkLog log = walk.finish();
  EXPECT_TRUE(log.report.completed) << log.report.stop_reason;
  EXPECT_FALSE(log.report.reached_goal);
  EXPECT_EQ(log.report.ssv_contact_cycles, 0) << "min " << log.report.ssv_min_clearance_m;
  std::printf("re-plans that took committed footsteps back: %d\n", withdrawals);
  EXPECT_GE(withdrawals, 1);  // creeping footsteps committed before the legs came near
  const double d_a = options().controller.rca.obstacle.activation_distance;
  for (const WalkSample& w : log.samples) {
    const double x0 = w.achieved.X_WF[0].translation().x(),
                 x1 = w.achieved.X_WF[1].translation().x();
    if (near_since < 0.0 && w.double_support && w.min_obstacle_distance < d_a &&
        std::abs(x0 - x1) < 1e-3) {
      near_since = w.t;
      feet_then = {x0, x1};
    }
    if (near_since >= 0.0) {
      EXPECT_LT(x0, feet_then[0] + 0.005) << "left foot on at t = " << w.t;
      EXPECT_LT(x1, feet_then[1] + 0.005) << "right foot on at t = " << w.t;
    }
  }
  EXPECT_GT(near_since, 0.0) << "the legs never came within d_a of the model";
  std::printf("legs within %.2f m of the model from t = %.2f s, feet at x = %.3f / %.3f m\n", d_a,
              near_since, feet_then[0], feet_then[1]);
  expect_finite(log);
}

// A 0.5 m wall, too large to cross, appearing just in front of the farthest committed foothold
// (its front 1 cm ahead of that sole's toe): the stance feet must stand the safety margin and
// their legs' lean over the wall (3 + 10.5 cm) in front of it, so the committed footsteps would
// end 12.5 cm past that stop, more than wait_overrun, and there is no way on from there; the
// unbegun ones can still stop in front of it. They are taken back: the robot stops where SSTA
// puts it and marks time there (wait_steps) as before any obstacle found too large, rather than
// walking into the margin and standing.
TEST(OnlineWalk, ATooLargeObstacleInTheMarginOfTheCommittedFootholdsTakesThemBack) {
  OnlineWalkOptions online;
  online.wait_steps = 2;
  OnlineWalk walk(test::lola(), test::lola_collision(), 4.0, 0.3, options(), online);
  while (walk.committed().size() < 5) ASSERT_TRUE(walk.step());
  double last = 0.0;
  for (const Footstep& f : walk.committed()) last = std::max(last, f.target.x);
  const double fl = lola_step_limits().foot_length;
  const double front = last + 0.5 * fl + 0.01;
  const double r = 0.25;
  walk.set_obstacles({Obstacle{1, {Ssv::line({front + r, -0.8, r}, {front + r, 0.8, r}, r)}}});
  const WalkLog log = expect_taken_back_then_finish(walk);
  EXPECT_FALSE(log.report.reached_goal);
  double farthest = 0.0;
  for (const Footstep& f : log.footsteps) farthest = std::max(farthest, f.target.x);
  const SstaOptions o;
  const double lean = o.shank_lean * (2.0 * r - o.lean_height);
  EXPECT_LE(farthest + 0.5 * fl + o.safety_margin + lean, front + 1e-6);
  // At the stop: the two feet side by side, then the two steps in place.
  int at_stop = 0;
  for (const Footstep& f : log.footsteps) at_stop += std::abs(f.target.x - farthest) < 1e-9;
  EXPECT_GE(at_stop, 4);
  EXPECT_EQ(log.report.ssv_contact_cycles, 0) << "min " << log.report.ssv_min_clearance_m;
  expect_finite(log);
}

// exp1's box sliding sideways into the path, its model updated every 0.1 s (as a tracker would):
// from 0.6 m left of exp1's place to it (x = 1.8 m) at 0.3 m/s it is in place at 2 s, early
// enough for SSTA, and the robot crosses it as if it had stood there; at 0.1 m/s it is still
// moving, across both feet's paths, when the robot reaches it, and the robot crosses it as the
// model stands when the footsteps over it are committed. Neither touches its model.
TEST(OnlineWalk, AnObstacleMovingIntoThePathIsCrossedOrStopsTheRobotWithoutContact) {
  const auto walk_with = [](double speed) {
    OnlineWalk walk(test::lola(), test::lola_collision(), 3.0, 0.3, options());
    double next = 0.0;
    while (true) {
      if (walk.time() >= next - 1e-9) {
        const double dy = std::max(0.0, 0.6 - speed * walk.time());
        Obstacle box = exp1_model(1.8);
        box.ssvs_W[0] = box.ssvs_W[0].transformed(
            Eigen::Isometry3d(Eigen::Translation3d(0.0, dy, 0.0)));
        walk.set_obstacles({box});
        next += 0.1;
      }
      if (!walk.step()) break;
    }
    EXPECT_GT(walk.replans().size(), 10u);
    return walk.finish();
  };
  const WalkLog fast = walk_with(0.3);
  EXPECT_TRUE(fast.report.completed) << fast.report.stop_reason;
  EXPECT_TRUE(fast.report.reached_goal) << fast.report.ssta_stop_reason;
  EXPECT_EQ(fast.report.ssv_contact_cycles, 0) << "min " << fast.report.ssv_min_clearance_m;
  ASSERT_EQ(fast.obstacles.size(), 1u);
  EXPECT_EQ(fast.obstacles[0].decision, ObstacleDecision::kOvercome);
  expect_finite(fast);
  const WalkLog slow = walk_with(0.1);
  EXPECT_TRUE(slow.report.completed) << slow.report.stop_reason;
  EXPECT_TRUE(slow.report.reached_goal) << slow.report.ssta_stop_reason;
  ASSERT_EQ(slow.obstacles.size(), 1u);
  EXPECT_EQ(slow.obstacles[0].decision, ObstacleDecision::kOvercome);
  EXPECT_EQ(slow.report.ssv_contact_cycles, 0) << "min " << slow.report.ssv_min_clearance_m;
  expect_finite(slow);
}

// exp1's box known from the start and removed at 3 s: the footsteps not yet committed are planned
// again without it and the robot walks on to the goal.
TEST(OnlineWalk, AnObstacleThatVanishesLetsTheRobotWalkOn) {
  OnlineWalk walk(test::lola(), test::lola_collision(), 3.0, 0.3, options());
  walk.set_obstacles({exp1_model(1.8)});
  const std::size_t with_box = walk.pending().size();
  while (walk.time() < 3.0) ASSERT_TRUE(walk.step());
  walk.set_obstacles({});
  ASSERT_EQ(walk.replans().size(), 2u);
  EXPECT_TRUE(walk.replans()[1].adopted);
  EXPECT_TRUE(walk.replans()[1].stop.empty());
  EXPECT_NE(walk.committed().size() + walk.pending().size(), with_box);
  while (walk.step()) {
  }
  const WalkLog log = walk.finish();
  EXPECT_TRUE(log.report.completed) << log.report.stop_reason;
  EXPECT_TRUE(log.report.reached_goal);
  // No footstep is an overcome pair any more: every step is an ordinary one.
  for (const Footstep& f : log.footsteps) EXPECT_LE(f.step_time, 1.0 + 1e-9);
  expect_finite(log);
}

// At 2.1 s the first footsteps, the right foot's landing at x = 1.5 m among them, are committed
// to the pattern generator; exp1's box appears on that foothold. The footsteps not yet begun are
// taken back (the generator rewinds, the CoM going on continuously) and SSTA plans the walk over
// the box, which the robot then steps over without touching its model.
TEST(OnlineWalk, AnObstacleOnACommittedFootholdTakesTheUnbegunFootstepsBack) {
  OnlineWalk walk(test::lola(), test::lola_collision(), 3.0, 0.3, options());
  while (walk.time() < 2.1) ASSERT_TRUE(walk.step());
  const std::size_t committed = walk.committed().size();
  ASSERT_GT(committed, 4u);
  bool on_it = false;
  for (const Footstep& f : walk.committed()) on_it = on_it || std::abs(f.target.x - 1.5) < 1e-9;
  ASSERT_TRUE(on_it);
  walk.set_obstacles({exp1_model(1.5)});
  ASSERT_EQ(walk.replans().size(), 1u);
  EXPECT_TRUE(walk.replans()[0].adopted) << walk.replans()[0].conflict;
  EXPECT_EQ(walk.replans()[0].withdrawn, static_cast<int>(committed));
  // The footsteps committed now are the new plan's: none lands on the box (x 1.4..1.6 m).
  for (const Footstep& f : walk.committed()) EXPECT_GT(std::abs(f.target.x - 1.5), 0.21);
  while (walk.step()) {
  }
  const WalkLog log = walk.finish();
  EXPECT_TRUE(log.report.completed) << log.report.stop_reason;
  EXPECT_TRUE(log.report.reached_goal) << log.report.ssta_stop_reason;
  EXPECT_EQ(log.report.ssv_contact_cycles, 0) << "min " << log.report.ssv_min_clearance_m;
  ASSERT_EQ(log.obstacles.size(), 1u);
  EXPECT_EQ(log.obstacles[0].decision, ObstacleDecision::kOvercome);
  std::printf("box on a committed foothold: %zu footsteps taken back, SSV clearance %.1f mm, "
              "ZMP margin %.1f mm\n",
              committed, log.report.ssv_min_clearance_m * 1e3, log.report.min_zmp_margin_m * 1e3);
  EXPECT_GT(log.report.min_zmp_margin_m, 0.02);
  expect_finite(log);
}

// The same box appearing on a committed foothold while the robot walks (footstep 3 under way,
// its foot just lifted off): the swing under way keeps its target, the footsteps after it are taken
// back. The CoM reference goes on without a jump and the walk crosses the box or stops before it,
// never touching it.
TEST(OnlineWalk, AnObstacleOnACommittedFootholdWhileWalkingIsPlannedAgainFromTheSwingUnderWay) {
  OnlineWalk walk(test::lola(), test::lola_collision(), 3.0, 0.3, options());
  while (current_swing(walk) != 3) ASSERT_TRUE(walk.step());
  ASSERT_GT(walk.committed().size(), 5u);
  const double foothold = walk.committed()[5].target.x;
  const std::size_t committed = walk.committed().size();
  walk.set_obstacles({exp1_model(foothold)});
  ASSERT_EQ(walk.replans().size(), 1u);
  EXPECT_TRUE(walk.replans()[0].adopted) << walk.replans()[0].conflict;
  EXPECT_EQ(walk.replans()[0].withdrawn, static_cast<int>(committed) - 4);
  while (walk.step()) {
  }
  const WalkLog log = walk.finish();
  EXPECT_TRUE(log.report.completed) << log.report.stop_reason;
  EXPECT_EQ(log.report.ssv_contact_cycles, 0) << "min " << log.report.ssv_min_clearance_m;
  std::printf("box on committed foothold x = %.2f m seen during footstep 3: reached goal %d (%s), "
              "SSV clearance %.1f mm, ZMP margin %.1f mm\n",
              foothold, log.report.reached_goal, log.report.ssta_stop_reason.c_str(),
              log.report.ssv_min_clearance_m * 1e3, log.report.min_zmp_margin_m * 1e3);
  EXPECT_GT(log.report.min_zmp_margin_m, 0.02);
  double worst = 0.0;
  for (std::size_t k = 1; k + 1 < log.samples.size(); ++k) {
    const Eigen::Vector3d a = log.samples[k + 1].ideal.p_WCm - 2.0 * log.samples[k].ideal.p_WCm +
                              log.samples[k - 1].ideal.p_WCm;
    worst = std::max(worst, a.norm() / (0.002 * 0.002));
  }
  EXPECT_LT(worst, 5.0) << "m/s^2";
  expect_finite(log);
}

// exp1's box coming towards the robot along its path, its model updated every 0.1 s: from
// x = 3 m at 0.1 m/s until it stops at 2.2 m, or at 0.2 m/s to 2.0 m. The footholds committed
// while it was farther away come to lie on it; the unbegun ones are taken back as it comes, and
// the robot steps over it where it stopped without touching it. (Slower, or stopping nearer,
// the box runs into feet that already stand: OnlineWalk does not predict obstacle motion.)
TEST(OnlineWalk, AnObstacleComingTowardsTheRobotIsSteppedOverOrStoppedForWithoutContact) {
  for (const auto& [speed, stop_x] : {std::pair{0.1, 2.2}, std::pair{0.2, 2.0}}) {
    SCOPED_TRACE(speed);
    OnlineWalk walk(test::lola(), test::lola_collision(), 3.5, 0.3, options());
    double next = 0.0;
    while (true) {
      if (walk.time() >= next - 1e-9) {
        walk.set_obstacles({exp1_model(std::max(stop_x, 3.0 - speed * walk.time()))});
        next += 0.1;
      }
      if (!walk.step()) break;
    }
    int withdrawals = 0;
    for (const ReplanRecord& r : walk.replans()) withdrawals += r.withdrawn > 0;
    const WalkLog log = walk.finish();
    std::printf("box coming at %.2f m/s to x = %.1f m: reached goal %d, %d withdrawals, SSV "
                "clearance %.1f mm at %.2f s (%s), ZMP margin %.1f mm (%s)\n",
                speed, stop_x, log.report.reached_goal, withdrawals,
                log.report.ssv_min_clearance_m * 1e3, log.report.closest_t,
                log.report.closest_link.c_str(), log.report.min_zmp_margin_m * 1e3,
                log.report.ssta_stop_reason.c_str());
    EXPECT_TRUE(log.report.completed) << log.report.stop_reason;
    EXPECT_GT(withdrawals, 0);
    EXPECT_TRUE(log.report.reached_goal) << log.report.ssta_stop_reason;
    EXPECT_EQ(log.report.ssv_contact_cycles, 0) << "min " << log.report.ssv_min_clearance_m;
    EXPECT_GT(log.report.min_zmp_margin_m, 0.02);
    expect_finite(log);
  }
}

// A change at any cycle around the start of the step over exp1's box: its model grows by 1 cm
// (the step over's swing is refreshed) while a second box appears on the last committed foothold
// (the unbegun footsteps are taken back). Whichever cycle it comes at, also the one at which the
// step over's phase begins, the re-plan is adopted and the walk ends without contact.
TEST(OnlineWalk, TakingFootstepsBackAtAnyCycleAroundAPhaseStartKeepsTheWalkWhole) {
  const Obstacle box = exp1_model(1.8);
  const WalkLog reference = walk_online(3.5, {box}, 0.0);
  int over = -1;
  for (std::size_t i = 0; i < reference.edits.size() && over < 0; ++i) {
    if (reference.edits[i].mode == SwingMode::kOver) over = static_cast<int>(i);
  }
  ASSERT_GE(over, 0);
  double t_begin = -1.0;
  for (const WalkSample& w : reference.samples) {
    if (w.step == over) {
      t_begin = w.t;
      break;
    }
  }
  ASSERT_GT(t_begin, 0.0);
  Obstacle grown = box;
  grown.ssvs_W[0] = grown.ssvs_W[0].with_radius(0.11);
  for (int k = -3; k <= 3; ++k) {
    const double t = t_begin + 0.002 * k;
    SCOPED_TRACE("change at t = " + std::to_string(t));
    OnlineWalk walk(test::lola(), test::lola_collision(), 3.5, 0.3, options());
    walk.set_obstacles({box});
    while (walk.time() < t - 1e-9) ASSERT_TRUE(walk.step());
    const double x = walk.committed().back().target.x;
    ASSERT_GT(x, 2.2);
    Obstacle second = exp1_model(x);
    second.id = 2;
    ASSERT_NO_THROW(walk.set_obstacles({grown, second}));
    const WalkLog log = expect_taken_back_then_finish(walk);
    EXPECT_EQ(log.report.ssv_contact_cycles, 0) << "min " << log.report.ssv_min_clearance_m;
    expect_finite(log);
  }
}

// Steps the walk until `until` [s], counting the heap allocations of the cycles that plan no
// pattern phase (a new phase, once per step, may allocate): {cycles counted, allocations}.
std::pair<long, long> steady_allocations(OnlineWalk& walk, double until) {
  long steady = 0, cycles = 0;
  while (walk.time() < until) {
    const long before = test::allocation_count();
    test::count_allocations(true);
    const bool go = walk.step();
    test::count_allocations(false);
    if (!go) break;
    if (walk.planned_last_step()) continue;
    steady += test::allocation_count() - before;
    ++cycles;
  }
  return {cycles, steady};
}

TEST(OnlineWalk, SteadyCyclesAllocateNothing) {
  OnlineWalk walk(test::lola(), test::lola_collision(), 2.3, 0.3, options());
  walk.set_obstacles({exp1_model(1.2)});
  const auto [cycles, steady] = steady_allocations(walk, 6.0);
  EXPECT_GT(cycles, 2500);
  EXPECT_EQ(steady, 0);
}

// After committed footsteps were taken back (exp1's box on a committed foothold at 2.1 s, the
// generator rewound and fading into the new future) the cycles allocate nothing either.
TEST(OnlineWalk, CyclesAfterTakingFootstepsBackAllocateNothing) {
  OnlineWalk walk(test::lola(), test::lola_collision(), 3.0, 0.3, options());
  while (walk.time() < 2.1) ASSERT_TRUE(walk.step());
  walk.set_obstacles({exp1_model(1.5)});
  ASSERT_EQ(walk.replans().size(), 1u);
  ASSERT_GT(walk.replans()[0].withdrawn, 0);
  const auto [cycles, steady] = steady_allocations(walk, 8.0);
  EXPECT_GT(cycles, 2500);
  EXPECT_EQ(steady, 0);
}

// look(): the held head tilt turns at OnlineWalkOptions::head_tilt_rate towards the target and
// the head follows it in the null space, while the walk's tasks go on as without it (the
// feet's and the CoM's task errors stay at the level of a walk with the head held), and the
// cycles turning the head allocate nothing.
TEST(OnlineWalk, TheHeadTurnsDownAtItsRateWhileTheWalkGoesOn) {
  OnlineWalk held(test::lola(), test::lola_collision(), 1.5, 0.3, options());
  OnlineWalk walk(test::lola(), test::lola_collision(), 1.5, 0.3, options());
  const int j = test::lola().joint_index("head_tilt");
  const double start = walk.head_tilt_held();
  while (walk.time() < 1.0) {
    ASSERT_TRUE(walk.step());
    ASSERT_TRUE(held.step());
  }
  walk.look(-0.5);
  EXPECT_DOUBLE_EQ(walk.head_tilt_target(), -0.5);
  const double t0 = walk.time();
  long allocations = 0;
  while (walk.time() < t0 + 0.2 - 1e-9) {
    const long before = test::allocation_count();
    test::count_allocations(true);
    const bool go = walk.step();
    test::count_allocations(false);
    ASSERT_TRUE(go);
    if (!walk.planned_last_step()) allocations += test::allocation_count() - before;
    ASSERT_TRUE(held.step());
  }
  EXPECT_EQ(allocations, 0);
  // 0.2 s at 1 rad/s: 0.2 rad of the way.
  EXPECT_NEAR(walk.head_tilt_held(), start - 0.2, 1e-9);
  while (walk.time() < 2.5) {
    ASSERT_TRUE(walk.step());
    ASSERT_TRUE(held.step());
  }
  EXPECT_DOUBLE_EQ(walk.head_tilt_held(), -0.5);
  // The null space has pulled the head most of the way, against the other costs it balances
  // (walking, even the held head sags by about 0.04 rad): measured 93 %.
  EXPECT_NEAR(walk.state().q[j] - held.state().q[j], -0.5 - start, 0.05);
  EXPECT_LT(walk.report().max_task_error_m, held.report().max_task_error_m + 1e-4);
  EXPECT_THROW(walk.look(-2.0), std::invalid_argument);  // beyond the joint's software limit
  EXPECT_THROW(walk.look(std::nan("")), std::invalid_argument);
}

TEST(OnlineWalk, RefusesBadArguments) {
  EXPECT_THROW(OnlineWalk(test::lola(), test::lola_collision(), std::nan(""), 0.3, options()),
               std::invalid_argument);
  EXPECT_THROW(OnlineWalk(test::lola(), test::lola_collision(), 2.0, 0.9, options()),
               std::invalid_argument);
  OnlineWalk walk(test::lola(), test::lola_collision(), 2.0, 0.3, options());
  EXPECT_THROW(walk.set_obstacles({Obstacle{3, {}}}), std::invalid_argument);
}

}  // namespace
}  // namespace hurdle::walking
