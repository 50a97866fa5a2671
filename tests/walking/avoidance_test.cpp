// SSTA and RCA (the paper's sections III-B and III-C): the collision cost and the RCA
// gradient against finite differences, the projection into the swing foot's coordinates only,
// the overshoot-free return to the planned foothold, each SSTA decision, and whole walks among
// the paper's obstacles (checked with the SSV distances of the collision model) and bad ones.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "geometry/bounding_box.hpp"
#include "tests/walking/walk_util.hpp"
#include "walking/collision_cost.hpp"
#include "walking/rca.hpp"
#include "walking/rmrc.hpp"
#include "walking/ssta.hpp"
#include "walking/walk.hpp"

namespace hurdle::walking {
namespace {

using Eigen::Vector3d;
using geometry::Ssv;
using ::testing::HasSubstr;

// The paper's models, placed as the built-in scenes place them (datasets/scene.cpp).
Obstacle exp1_model(double x = 1.2) {
  return {1, {Ssv::line({x, -0.217 - 0.175, 0.07}, {x, -0.217 + 0.175, 0.07}, 0.10)}};
}
Obstacle exp2_model(double x = 1.2) {
  return {2, {Ssv::triangle({x, -0.085, 0.0}, {x, 0.045, 0.0}, {x, -0.02, 0.30}, 0.045)}};
}

TEST(CollisionCost, SlopeAndCurvatureAreTheDerivativesAcrossThePieces) {
  for (double tc : {0.0, 0.3, 0.5, 0.8}) {
    const CollisionCost c{0.08, 1.5, tc};
    EXPECT_NEAR(c.slope(0.0), -1.5, 1e-12) << tc;
    for (double d = -0.05; d < 0.1; d += 0.00137) {
      const double h = 1e-6;
      EXPECT_NEAR(c.slope(d), (c.value(d + h) - c.value(d - h)) / (2 * h), 1e-6) << tc << " " << d;
      EXPECT_NEAR(c.curvature(d), (c.slope(d + h) - c.slope(d - h)) / (2 * h), 1e-4)
          << tc << " " << d;
    }
    // Continuous value, slope and curvature where the pieces join.
    for (double d : {tc * 0.08, 0.08}) {
      const double e = 1e-9;
      EXPECT_NEAR(c.value(d - e), c.value(d + e), 1e-8);
      EXPECT_NEAR(c.slope(d - e), c.slope(d + e), 1e-7);
      EXPECT_NEAR(c.curvature(d - e), c.curvature(d + e), 1e-5);
    }
    EXPECT_EQ(c.value(0.08), 0.0);
    EXPECT_EQ(c.slope(0.2), 0.0);
    EXPECT_GT(c.value(-0.05), c.value(0.0));  // penetration costs more
  }
  EXPECT_THROW(CollisionCost({0.0, 1.0, 0.0}).validate("t"), std::invalid_argument);
  EXPECT_THROW(CollisionCost({0.05, 1.0, 1.0}).validate("t"), std::invalid_argument);
}

// A posture with the right foot lifted near the exp1 obstacle, and the collision result.
struct RcaFixture : ::testing::Test {
  const RobotModel& model = test::lola();
  const CollisionModel& collision = test::lola_collision();
  RobotState state;
  geometry::CollisionEnvironment env;
  RcaFixture() {
    state.q = nominal_posture(model);
    state.q[model.joint_index("right_hip_flexion")] = -0.9;
    state.q[model.joint_index("right_knee")] = 1.3;
    state.X_WB.translation() = Vector3d(1.0, 0.0, 0.86);
    geometry::CollisionEnvironment::Options o;
    o.culling = false;
    o.self_activation_distance = 0.05;
    env = collision.make_environment(o);
    // Skewed against the foot's edges: with parallel edges the distance has a kink under a
    // rotation of the leg (the closest points jump along them), and no derivative to compare.
    env.add_obstacle(1, {Ssv::line({1.12, -0.40, 0.06}, {1.26, -0.02, 0.09}, 0.10)});
  }
  double cost(Rca& rca, const RobotState& s, Eigen::VectorXd* g) {
    KinematicsData kin(model);
    forward_kinematics(model, s, kin);
    std::vector<Eigen::Isometry3d> X(collision.segments.size());
    for (std::size_t i = 0; i < X.size(); ++i) X[i] = kin.X_WB[collision.segments[i].body];
    geometry::CollisionResult r;
    env.evaluate(X, r);
    return rca.evaluate_cost(kin, r, index(Side::kRight), s.q, g);
  }
};

// Central differences of the cost against its gradient, joint by joint; returns how many
// joints had a gradient that is not zero.
int expect_gradient_matches(RcaFixture& f, Rca& rca, const RobotState& state) {
  Eigen::VectorXd g;
  EXPECT_GT(f.cost(rca, state, &g), 0.0);
  int checked = 0;
  for (int j = 0; j < f.model.joint_count(); ++j) {
    const double h = 1e-6;
    RobotState p = state, m = state;
    p.q[j] += h;
    m.q[j] -= h;
    const double fd = (f.cost(rca, p, nullptr) - f.cost(rca, m, nullptr)) / (2 * h);
    EXPECT_NEAR(g[6 + j], fd, 1e-5 * std::max(1.0, std::abs(fd))) << f.model.joint(j).name;
    checked += std::abs(fd) > 1e-6;
  }
  return checked;
}

TEST_F(RcaFixture, GradientMatchesFiniteDifferences) {
  RcaOptions o;
  o.enabled = true;
  o.obstacle.activation_distance = 0.3;  // every leg segment near the box contributes
  o.limit_buffer = 0.8;                  // and several joints' limit costs
  Rca rca(model, collision, o, Eigen::VectorXd::Ones(model.dof()));
  EXPECT_GE(expect_gradient_matches(*this, rca, state), 4);  // not a test of zeros
}

// Past the software limit the joint-limit part steepens (hard_limit_weight), its gradient still
// the cost's derivative.
TEST_F(RcaFixture, PastTheSoftwareLimitTheLimitGradientSteepensTowardsTheHardwareLimit) {
  const int ankle = model.joint_index("left_ankle_adduction");
  const Joint& joint = model.joint(ankle);
  RobotState past = state;
  past.q[ankle] = joint.soft_lower - 0.5 * (joint.soft_lower - joint.lower);
  past.X_WB.translation().x() -= 2.0;  // far from the obstacle: the limits alone
  RcaOptions o;
  o.enabled = true;
  Rca rca(model, collision, o, Eigen::VectorXd::Ones(model.dof()));
  EXPECT_GE(expect_gradient_matches(*this, rca, past), 1);
  RcaOptions soft_only = o;
  soft_only.hard_limit_weight = 0.0;
  Rca soft(model, collision, soft_only, Eigen::VectorXd::Ones(model.dof()));
  Eigen::VectorXd g, g_soft;
  cost(rca, past, &g);
  cost(soft, past, &g_soft);
  // Below its lower limits the cost grows as the joint goes further down (a negative
  // derivative); the steeper part adds hard_limit_weight x (halfway past) to its size.
  EXPECT_LT(g_soft[6 + ankle], 0.0);
  EXPECT_NEAR(g[6 + ankle] - g_soft[6 + ankle], -0.5 * o.hard_limit_weight, 1e-9);
  // Inside the software limits nothing changes.
  Eigen::VectorXd g_in, g_in_soft;
  RobotState inside = state;
  inside.X_WB.translation().x() -= 2.0;
  cost(rca, inside, &g_in);
  cost(soft, inside, &g_in_soft);
  EXPECT_EQ(g_in, g_in_soft);
}

TEST_F(RcaFixture, ProjectsIntoTheSwingFootOnlyAndPushesItAway) {
  ControllerOptions c;
  c.rca.enabled = true;
  RmrcController controller(model, collision, c, state, nominal_posture(model));
  controller.add_obstacle(1, exp1_model().ssvs_W);
  TaskReference ideal = controller.achieved();  // hold the current pose as w0
  const double d0 = controller.self_collision().closest_obstacle_pair()->closest.distance;
  ASSERT_LT(d0, c.rca.obstacle.activation_distance);
  SwingContext swing{index(Side::kRight), 0.5, 0.3};
  for (int k = 0; k < 20; ++k) controller.step(ideal, swing);
  const TaskReference& w1 = controller.modified_reference();
  // Untouched: the stance foot, the CoM and the torso.
  EXPECT_TRUE(w1.X_WF[0].isApprox(ideal.X_WF[0], 0.0));
  EXPECT_EQ(w1.p_WCm, ideal.p_WCm);
  EXPECT_EQ(w1.R_WT, ideal.R_WT);
  EXPECT_EQ(w1.v_WF[0], ideal.v_WF[0]);
  // The swing foot moved and the obstacle is farther.
  EXPECT_GT((w1.X_WF[1].translation() - ideal.X_WF[1].translation()).norm(), 1e-3);
  const double d1 = controller.self_collision().closest_obstacle_pair()->closest.distance;
  EXPECT_GT(d1, d0);
}

// A trailing right leg near full stretch (a long step's lift-off) with an obstacle just in
// front of its toe: RCA pushes the foot back and up. Its modification keeps the swing ankle
// within RcaOptions::max_reach of the leg's length from the hip (or the ideal ankle's distance,
// where farther); without that bound the push straightens the knee (at that singularity the
// pelvis joints ran into their hardware limits on a perceived walk).
TEST_F(RcaFixture, TheModificationKeepsTheSwingAnkleWithinTheLegsReach) {
  RobotState trailing = state;
  trailing.q = nominal_posture(model);
  const int hip = model.joint_index("right_hip_flexion"), knee = model.joint_index("right_knee");
  trailing.q[hip] = 0.45;
  trailing.q[knee] = 0.30;
  trailing.q[model.joint_index("right_ankle_flexion")] = -0.70;
  const int thigh = model.body_index("right_thigh"), ankle = model.body_index("right_ankle_link"),
            shank = model.body_index("right_shank"), sole = model.body_index("right_sole");
  KinematicsData kin(model);
  forward_kinematics(model, trailing, kin);
  const double leg = (kin.X_WB[shank].translation() - kin.X_WB[thigh].translation()).norm() +
                     (kin.X_WB[ankle].translation() - kin.X_WB[shank].translation()).norm();
  const Vector3d ankle_F = kin.X_WB[sole].inverse() * kin.X_WB[ankle].translation();
  const Vector3d toe = kin.X_WB[sole] * Vector3d(0.11, 0.0, 0.0);
  const double d_ideal = (kin.X_WB[ankle].translation() - kin.X_WB[thigh].translation()).norm();
  ASSERT_GT(d_ideal, 0.9 * leg);  // near full stretch
  // A low bar across the foot's path 2 cm in front of its toe.
  const std::vector<Ssv> bar = {Ssv::line({toe.x() + 0.07, toe.y() - 0.3, 0.05},
                                          {toe.x() + 0.07, toe.y() + 0.3, 0.05}, 0.05)};
  const auto farthest_ankle = [&](double max_reach, double* knee_min) {
    ControllerOptions c;
    c.rca.enabled = true;
    c.rca.max_reach = max_reach;
    RmrcController controller(model, collision, c, trailing, nominal_posture(model));
    controller.add_obstacle(1, bar);
    const TaskReference ideal = controller.achieved();
    const SwingContext swing{index(Side::kRight), 0.1, 0.8};
    double farthest = 0.0;
    *knee_min = 1e9;
    KinematicsData k(model);
    for (int i = 0; i < 250; ++i) {
      const CycleReport& c = controller.step(ideal, swing);
      // Held back towards the bar, the foot still keeps clear of it.
      EXPECT_GT(c.rca.min_swing_obstacle_distance, 0.0) << max_reach << " at cycle " << i;
      forward_kinematics(model, controller.state(), k);
      const Vector3d a = controller.modified_reference().X_WF[index(Side::kRight)] * ankle_F;
      farthest = std::max(farthest, (a - k.X_WB[thigh].translation()).norm());
      *knee_min = std::min(*knee_min, controller.state().q[knee]);
    }
    return farthest;
  };
  double knee_bounded = 0.0, knee_free = 0.0;
  const double bounded = farthest_ankle(0.98, &knee_bounded);
  const double free = farthest_ankle(0.0, &knee_free);
  std::printf(
      "leg %.3f m, ideal ankle %.4f m from the hip; modified: %.4f m (knee >= %.3f rad), "
      "unbounded %.4f m (knee >= %.3f rad)\n",
      leg, d_ideal, bounded, knee_bounded, free, knee_free);
  EXPECT_GT(free, std::max(0.98 * leg, d_ideal) + 0.003) << "RCA did not push the foot outward";
  EXPECT_LE(bounded, std::max(0.98 * leg, d_ideal) + 0.002);
  EXPECT_GT(knee_bounded, knee_free);
}

// A walk of `distance` [m] in 0.3 m steps among `obstacles`, SSTA and RCA on (RCA's controller).
WalkLog walk_with_rca(double distance, std::vector<Obstacle> obstacles,
                      const SstaOptions& ssta = {}) {
  WalkOptions o;
  o.controller = rca_controller_options();
  o.ssta = ssta;
  return run_obstacle_walk(test::lola(), test::lola_collision(), distance, 0.3,
                           std::move(obstacles), o);
}

const WalkLog& exp1_walk() {
  static const WalkLog log = walk_with_rca(2.4, {exp1_model()});
  return log;
}
const WalkLog& exp2_walk() {
  static const WalkLog log = walk_with_rca(2.4, {exp2_model()});
  return log;
}

// No sole corner (toe and heel of a pitched foot too) below the floor; every value finite.
void expect_sane(const WalkLog& log) {
  for (const WalkSample& w : log.samples) {
    for (int f = 0; f < 2; ++f) {
      ASSERT_TRUE(w.achieved.X_WF[f].matrix().allFinite()) << w.t;
      ASSERT_TRUE(w.modified.X_WF[f].matrix().allFinite()) << w.t;
      for (double sx : {-0.11, 0.11}) {
        for (double sy : {-0.07, 0.07}) {
          ASSERT_GT((w.achieved.X_WF[f] * Vector3d(sx, sy, 0)).z(), -1e-3)
              << "sole corner below the floor at t = " << w.t;
        }
      }
    }
  }
  for (const RobotState& s : log.states) ASSERT_TRUE(s.q.allFinite());
}

// The walk reached its goal without touching an obstacle's SSVs, and is sane.
void expect_crossed(const WalkLog& log) {
  EXPECT_TRUE(log.report.completed) << log.report.stop_reason;
  EXPECT_TRUE(log.report.reached_goal);
  EXPECT_GT(log.report.min_clearance_m, 0.0);
  expect_sane(log);
}

TEST(Avoidance, Exp1RightFootOverLeftFootAroundWithoutContact) {
  const WalkLog& log = exp1_walk();
  const WalkReport& r = log.report;
  ASSERT_TRUE(r.completed) << r.stop_reason;
  ASSERT_EQ(log.obstacles.size(), 1u);
  const ObstaclePlan& op = log.obstacles[0];
  EXPECT_EQ(op.decision, ObstacleDecision::kOvercome);
  EXPECT_EQ(op.swing[index(Side::kRight)], SwingMode::kOver);
  EXPECT_EQ(op.swing[index(Side::kLeft)], SwingMode::kAround);
  EXPECT_NEAR(op.shift[index(Side::kLeft)], 0.038 + SstaOptions{}.lateral_margin, 2e-3);
  EXPECT_GT(r.min_clearance_m, 0.0);  // SSV distances of the collision model
  EXPECT_EQ(r.contact_cycles, 0);
  EXPECT_GT(r.max_swing_height_m[index(Side::kRight)], 0.17);  // over the paper's SSV top
  EXPECT_TRUE(r.reached_goal);
  EXPECT_LT(r.max_task_error_m, 5e-3);
  // Both feet end beyond the obstacle.
  for (int f = 0; f < 2; ++f) EXPECT_GT(log.samples.back().achieved.X_WF[f].translation().x(), 1.4);
  expect_sane(log);
}

// report.json of the exp1 walk: per obstacle the decision and each foot's swing, per foot the
// swing height and sideways shift, and the clearance keys, as the walk measured them.
TEST(Avoidance, Exp1ReportNamesTheDecisionsTheFeetAndTheClearance) {
  const WalkLog& log = exp1_walk();
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "hurdle_avoidance_report_test";
  std::filesystem::remove_all(dir);
  write_walk(log, test::lola(), dir.string());
  std::ifstream in(dir / "report.json");
  const nlohmann::json r = nlohmann::json::parse(in);
  ASSERT_EQ(r.at("obstacles").size(), 1u);
  const nlohmann::json& o = r.at("obstacles")[0];
  EXPECT_EQ(o.at("id").get<int>(), 1);
  EXPECT_EQ(o.at("decision").get<std::string>(), "overcome");
  EXPECT_EQ(o.at("feet").at("right").at("swing").get<std::string>(), "over");
  EXPECT_EQ(o.at("feet").at("left").at("swing").get<std::string>(), "around");
  const WalkReport& w = log.report;
  const nlohmann::json& feet = r.at("feet");
  EXPECT_DOUBLE_EQ(feet.at("right").at("max_swing_height_m").get<double>(),
                   w.max_swing_height_m[index(Side::kRight)]);
  EXPECT_DOUBLE_EQ(feet.at("left").at("max_lateral_shift_m").get<double>(),
                   w.max_lateral_shift_m[index(Side::kLeft)]);
  EXPECT_DOUBLE_EQ(r.at("min_clearance_m").get<double>(), w.min_clearance_m);
  EXPECT_EQ(r.at("contact_cycles").get<int>(), 0);
  EXPECT_EQ(r.at("collisions").get<int>(), 0);
  EXPECT_GT(r.at("rca_cycle_time_us").get<double>(), 0.0);
  EXPECT_EQ(r.at("closest").at("link").get<std::string>(), w.closest_link);
  EXPECT_EQ(r.at("closest").at("p_W").size(), 3u);
  std::filesystem::remove_all(dir);
}

TEST(Avoidance, Exp2BothFeetAroundWithoutContact) {
  const WalkLog& log = exp2_walk();
  const WalkReport& r = log.report;
  ASSERT_TRUE(r.completed) << r.stop_reason;
  ASSERT_EQ(log.obstacles.size(), 1u);
  EXPECT_EQ(log.obstacles[0].decision, ObstacleDecision::kOvercome);
  EXPECT_EQ(log.obstacles[0].swing[0], SwingMode::kAround);
  EXPECT_EQ(log.obstacles[0].swing[1], SwingMode::kAround);
  EXPECT_GT(log.obstacles[0].shift[0], 0.0);  // left foot to the left
  EXPECT_LT(log.obstacles[0].shift[1], 0.0);  // right foot to the right
  EXPECT_GT(r.min_clearance_m, 0.0);
  EXPECT_EQ(r.collisions, 0);
  expect_sane(log);
}

TEST(Avoidance, WithoutAvoidanceTheSameWalkCollides) {
  WalkOptions o;
  o.avoidance = Avoidance::kNone;
  const WalkLog log =
      run_obstacle_walk(test::lola(), test::lola_collision(), 2.4, 0.3, {exp1_model()}, o);
  EXPECT_LT(log.report.min_clearance_m, 0.0);
  EXPECT_GE(log.report.collisions, 1);
  EXPECT_GT(log.report.contact_cycles, 0);
  EXPECT_THAT(log.report.closest_link, HasSubstr("_"));  // a named link
}

// RCA's return (equation 14): from its start to touch-down each coordinate of e_F = w1 - w0
// keeps its sign (no overshoot) and is zero at touch-down: the foot lands on the foothold.
TEST(Avoidance, ModificationReturnsToZeroWithoutOvershootByTouchDown) {
  const WalkLog& log = exp1_walk();
  int returns = 0;
  Eigen::Matrix<double, 3, 1> start = Eigen::Vector3d::Zero();
  bool returning = false;
  for (std::size_t k = 0; k + 1 < log.samples.size(); ++k) {
    const WalkSample& w = log.samples[k];
    if (w.cycle.rca.returning && !returning) start = w.cycle.rca.error.head<3>(), ++returns;
    returning = w.cycle.rca.returning;
    if (returning) {
      const Eigen::Vector3d e = w.cycle.rca.error.head<3>();
      for (int i = 0; i < 3; ++i) {
        EXPECT_GE(e[i] * start[i], -1e-12) << "overshoot at t = " << w.t;
      }
    }
    // Touch-down: the first double-support sample after a swing tracks w0 again.
    if (!w.double_support && log.samples[k + 1].double_support) {
      EXPECT_LT(w.cycle.rca.error.norm(), 1e-3) << w.t;
      const WalkSample& n = log.samples[k + 1];
      for (int f = 0; f < 2; ++f) {
        EXPECT_LT((n.modified.X_WF[f].translation() - n.ideal.X_WF[f].translation()).norm(), 1e-12);
      }
    }
  }
  EXPECT_GE(returns, 4);
}

// An 8 cm deep, 35 cm wide box of height h where exp1's stands, enclosed exactly by two
// triangle-SSVs over its mid-plane (radius half its depth).
Obstacle box_8cm(double h) {
  const Vector3d a(1.2, -0.392, 0.0), b(1.2, -0.042, 0.0), c(1.2, -0.042, h), d(1.2, -0.392, h);
  return {11, {Ssv::triangle(a, b, c, 0.04), Ssv::triangle(a, c, d, 0.04)}};
}

// A large round model beside the left foot's path whose centre is higher than the swing sole
// (a perceived sphere's SSV reaching below the floor): RCA pushes the sole inward, down and
// rolled. While the modification returns, the modified sole's lowest corner still keeps the
// floor margin (or the ideal sole's height where lower), so the achieved foot, lagging, stays
// above the floor (with only the floor as the bound while returning: 0.77 mm under it).
TEST(Avoidance, ASoleRolledByAModelBesideItStaysAboveTheFloorWhileReturning) {
  WalkOptions o;
  o.controller = rca_controller_options();
  o.avoidance = Avoidance::kRca;
  double lowest = 1e9, lowest_returning = 1e9;
  for (double x : {0.55, 0.8, 1.05}) {
    const Obstacle ball{1, {Ssv::point({x, 0.09 + 0.36, 0.15}, 0.3)}};
    const WalkLog log =
        run_obstacle_walk(test::lola(), test::lola_collision(), 1.5, 0.3, {ball}, o);
    ASSERT_TRUE(log.report.completed) << log.report.stop_reason;
    for (const WalkSample& w : log.samples) {
      if (w.double_support || !w.cycle.rca.active) continue;
      for (int f = 0; f < 2; ++f) {
        if (w.ideal.X_WF[f].translation().z() < 1e-4) continue;  // the stance sole
        for (double sx : {-0.11, 0.11}) {
          for (double sy : {-0.07, 0.07}) {
            const double z = (w.achieved.X_WF[f] * Vector3d(sx, sy, 0)).z();
            lowest = std::min(lowest, z);
            if (w.cycle.rca.returning) lowest_returning = std::min(lowest_returning, z);
          }
        }
      }
    }
  }
  std::printf("lowest swing sole corner %.5f m, while returning %.5f m\n", lowest,
              lowest_returning);
  ASSERT_LT(lowest_returning, 1.0) << "RCA never acted while returning";
  EXPECT_GT(lowest_returning, -0.5e-3);
  EXPECT_GT(lowest, -0.5e-3);
}

// The highest 8 cm deep box stepped over: 22 cm (its SSV top 26 cm, SstaOptions::max_over_height);
// 24 cm is too large and the robot stops in front of it.

TEST(Avoidance, StepsOverA22cmBoxAndStopsBeforeA24cmOne) {
  const WalkLog over = walk_with_rca(2.4, {box_8cm(0.22)});
  ASSERT_TRUE(over.report.completed) << over.report.stop_reason;
  ASSERT_EQ(over.obstacles.size(), 1u);
  EXPECT_EQ(over.obstacles[0].swing[index(Side::kRight)], SwingMode::kOver);
  EXPECT_TRUE(over.report.reached_goal);
  EXPECT_GT(over.report.min_clearance_m, 0.0);
  EXPECT_GT(over.report.max_swing_height_m[index(Side::kRight)], 0.26);
  expect_sane(over);
  const WalkLog stop = walk_with_rca(2.4, {box_8cm(0.24)});
  EXPECT_TRUE(stop.report.completed) << stop.report.stop_reason;
  EXPECT_FALSE(stop.report.reached_goal);
  EXPECT_THAT(stop.report.ssta_stop_reason, HasSubstr("too high"));
  EXPECT_GT(stop.report.min_clearance_m, 0.0);
}

StepLimits limits() { return lola_step_limits(); }

TEST(Ssta, StepsBesideAnObstacleInOneFootsPath) {
  // A 6 cm ball between the feet's paths, reaching 6 cm into the left one's.
  const Obstacle cube{7, {Ssv::point({1.0, 0.05, 0.03}, 0.03)}};
  const SstaPlan plan = plan_ssta(0.0, 2.0, 0.3, std::span(&cube, 1), limits());
  ASSERT_EQ(plan.obstacles.size(), 1u);
  EXPECT_EQ(plan.obstacles[0].decision, ObstacleDecision::kStepBeside);
  EXPECT_EQ(plan.obstacles[0].swing[index(Side::kLeft)], SwingMode::kAround);
  EXPECT_GT(plan.obstacles[0].shift[index(Side::kLeft)], 0.0);  // outwards, away from it
  EXPECT_FALSE(plan.stops_early);
  // No left foothold overlaps the obstacle's box.
  const geometry::GravityAlignedBox& b = plan.obstacles[0].box;
  for (const Footstep& s : plan.footsteps) {
    if (s.swing != Side::kLeft) continue;
    const bool x_overlap = std::abs(s.target.x - b.center.x()) < 0.11 + 0.5 * b.size.x();
    const bool y_overlap = std::abs(s.target.y - b.center.y()) < 0.07 + 0.5 * b.size.y();
    EXPECT_FALSE(x_overlap && y_overlap) << s.target.x << " " << s.target.y;
  }
}

TEST(Ssta, TooLargeObstacleStopsTheRobotInFrontOfItAndSaysWhy) {
  // A wall 0.8 m high and 1.2 m wide across the path.
  const Obstacle wall{3, {Ssv::triangle({1.5, -0.6, 0.0}, {1.5, 0.6, 0.0}, {1.5, 0.6, 0.8}, 0.05),
                          Ssv::triangle({1.5, -0.6, 0.0}, {1.5, 0.6, 0.8}, {1.5, -0.6, 0.8}, 0.05)}};
  const SstaPlan plan = plan_ssta(0.0, 3.0, 0.3, std::span(&wall, 1), limits());
  ASSERT_EQ(plan.obstacles.size(), 1u);
  EXPECT_EQ(plan.obstacles[0].decision, ObstacleDecision::kTooLarge);
  EXPECT_TRUE(plan.stops_early);
  EXPECT_THAT(plan.stop_reason, ::testing::AnyOf(HasSubstr("too high"), HasSubstr("too deep")));
  EXPECT_THAT(plan.stop_reason, HasSubstr("obstacle 3"));
  const double front = plan.obstacles[0].box.center.x() - 0.5 * plan.obstacles[0].box.size.x();
  for (const Footstep& s : plan.footsteps) EXPECT_LE(s.target.x + 0.11, front - 0.03 + 1e-9);
  // The reason names how far in front of it the toes stand (the margin and the legs' lean).
  const auto stated = [](const SstaPlan& p) {
    const std::size_t at = p.stop_reason.find("stops ");
    return at == std::string::npos ? -1.0 : std::stod(p.stop_reason.substr(at + 6));
  };
  ASSERT_FALSE(plan.footsteps.empty());
  EXPECT_NEAR(stated(plan), front - (plan.footsteps.back().target.x + 0.11), 1e-3)
      << plan.stop_reason;
  // With a stop margin (the closed loop's) the feet stand that much farther back in front of
  // an obstacle reaching the knees (stop_margin_height), and say so; in front of a lower one
  // (a 0.3 m wall, too high to step over and too wide to go around) they do not.
  SstaOptions back;
  back.stop_margin = 0.03;
  const SstaPlan farther = plan_ssta(0.0, 3.0, 0.3, std::span(&wall, 1), limits(), back);
  ASSERT_FALSE(farther.footsteps.empty());
  EXPECT_NEAR(farther.footsteps.back().target.x, plan.footsteps.back().target.x - 0.03, 1e-9);
  EXPECT_NEAR(stated(farther), stated(plan) + 0.03, 1e-3) << farther.stop_reason;
  const Obstacle low{4, {Ssv::line({1.5, -0.6, 0.15}, {1.5, 0.6, 0.15}, 0.15)}};
  const SstaPlan low_plan = plan_ssta(0.0, 3.0, 0.3, std::span(&low, 1), limits());
  const SstaPlan low_back = plan_ssta(0.0, 3.0, 0.3, std::span(&low, 1), limits(), back);
  ASSERT_TRUE(low_plan.stops_early);
  ASSERT_FALSE(low_plan.footsteps.empty());
  ASSERT_FALSE(low_back.footsteps.empty());
  EXPECT_DOUBLE_EQ(low_back.footsteps.back().target.x, low_plan.footsteps.back().target.x);
  back.stop_margin = -0.01;
  EXPECT_THROW(back.validate(), std::invalid_argument);
  // And walked: the robot stands in front of it, no contact.
  const WalkLog log = walk_with_rca(3.0, {wall});
  EXPECT_TRUE(log.report.completed) << log.report.stop_reason;
  EXPECT_FALSE(log.report.reached_goal);
  EXPECT_GT(log.report.min_clearance_m, 0.0);
  expect_sane(log);
}

TEST(Ssta, TooDeepObstacleIsTooLarge) {
  const Obstacle deep{4, {Ssv::line({1.2, 0.0, 0.05}, {1.8, 0.0, 0.05}, 0.2)}};
  const SstaPlan plan = plan_ssta(0.0, 3.0, 0.3, std::span(&deep, 1), limits());
  ASSERT_EQ(plan.obstacles.size(), 1u);
  EXPECT_EQ(plan.obstacles[0].decision, ObstacleDecision::kTooLarge);
  EXPECT_THAT(plan.obstacles[0].reason, HasSubstr("too deep"));
}

// A 20 cm high rail 50 cm deep between the feet's paths: too deep to overcome in one step; with
// straddling allowed (SstaOptions::max_straddle_height) the feet pass it in several steps,
// their footholds beside it shifted outward by the lateral margin.
TEST(Ssta, ADeepObstacleBetweenTheFeetIsPassedInStepsWhenStraddlingIsAllowed) {
  const Obstacle rail{8, {Ssv::line({1.2, 0.0, 0.15}, {1.6, 0.0, 0.15}, 0.05)}};
  const SstaPlan refused = plan_ssta(0.0, 3.0, 0.3, std::span(&rail, 1), limits());
  ASSERT_EQ(refused.obstacles.size(), 1u);
  EXPECT_EQ(refused.obstacles[0].decision, ObstacleDecision::kTooLarge);
  EXPECT_THAT(refused.obstacles[0].reason, HasSubstr("too deep"));
  SstaOptions o;
  o.max_straddle_height = 0.35;
  const SstaPlan plan = plan_ssta(0.0, 3.0, 0.3, std::span(&rail, 1), limits(), o);
  ASSERT_EQ(plan.obstacles.size(), 1u);
  const ObstaclePlan& op = plan.obstacles[0];
  EXPECT_EQ(op.decision, ObstacleDecision::kOvercome);
  EXPECT_GE(op.passage_steps, 2);
  EXPECT_EQ(op.swing[0], SwingMode::kAround);
  EXPECT_EQ(op.swing[1], SwingMode::kAround);
  EXPECT_FALSE(plan.stops_early);
  // Every foothold whose sole reaches along the rail stands beside it, the margin kept.
  const double x0 = op.box.center.x() - 0.5 * op.box.size.x();
  const double x1 = op.box.center.x() + 0.5 * op.box.size.x();
  const double half = 0.5 * op.box.size.y();
  int beside = 0;
  for (const Footstep& s : plan.footsteps) {
    if (s.target.x + 0.11 < x0 || s.target.x - 0.11 > x1) continue;
    ++beside;
    EXPECT_GE(std::abs(s.target.y) - 0.07, half + o.lateral_margin - 1e-9) << s.target.x;
  }
  EXPECT_GE(beside, 2);
  // Walked with SSTA alone: no contact, at the goal.
  WalkOptions w;
  w.avoidance = Avoidance::kSsta;
  w.ssta = o;
  const WalkLog log = run_obstacle_walk(test::lola(), test::lola_collision(), 3.0, 0.3, {rail}, w);
  expect_crossed(log);
}

// A box covering the right foot's path (exp1's place), `depth` deep along the walk and `top`
// high: its eight corners as point-SSVs of 5 mm.
Obstacle box_at_exp1(double depth, double top) {
  Obstacle o{12, {}};
  const double r = 0.005;
  for (int i = 0; i < 8; ++i) {
    const Vector3d c((i & 1) ? 1.2 + depth - r : 1.2 + r, (i & 2) ? -0.042 - r : -0.392 + r,
                     (i & 4) ? top - r : r);
    o.ssvs_W.push_back(Ssv::point(c, r));
  }
  return o;
}

TEST(Ssta, TheHighestBoxToStepOverIsLowerOnTheLongestSteps) {
  const SstaOptions o;
  EXPECT_DOUBLE_EQ(o.over_height_limit(0.30), o.max_over_height);
  EXPECT_DOUBLE_EQ(o.over_height_limit(o.long_over_step), o.max_over_height);
  EXPECT_DOUBLE_EQ(o.over_height_limit(o.max_overcome_step), o.max_over_height_longest);
  EXPECT_NEAR(o.over_height_limit(0.5 * (o.long_over_step + o.max_overcome_step)),
              0.5 * (o.max_over_height + o.max_over_height_longest), 1e-12);
  EXPECT_LT(o.max_over_height_longest, o.max_over_height);
  // A 25.5 cm box: stepped over when 8 cm deep (a 0.45 m step), too high when 18 cm deep (the
  // longest step, 0.52 m); a 23.5 cm one of that depth is stepped over.
  const auto right_swing = [&](double depth, double top) {
    const Obstacle box = box_at_exp1(depth, top);
    const SstaPlan plan = plan_ssta(0.0, 3.0, 0.3, std::span(&box, 1), limits(), o);
    EXPECT_EQ(plan.obstacles.size(), 1u);
    return plan;
  };
  const SstaPlan shallow = right_swing(0.08, 0.255);
  EXPECT_EQ(shallow.obstacles[0].decision, ObstacleDecision::kOvercome);
  EXPECT_EQ(shallow.obstacles[0].swing[index(Side::kRight)], SwingMode::kOver);
  const SstaPlan deep = right_swing(0.18, 0.255);
  EXPECT_EQ(deep.obstacles[0].decision, ObstacleDecision::kTooLarge);
  EXPECT_THAT(deep.stop_reason, HasSubstr("the highest to step over on a 0.52 m step is 0.24 m"));
  const SstaPlan lower = right_swing(0.18, 0.235);
  EXPECT_EQ(lower.obstacles[0].decision, ObstacleDecision::kOvercome);
  EXPECT_EQ(lower.obstacles[0].swing[index(Side::kRight)], SwingMode::kOver);
  // The limit of the longest steps cannot exceed the general one, nor its step the longest.
  SstaOptions bad;
  bad.max_over_height_longest = bad.max_over_height + 0.01;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = SstaOptions{};
  bad.long_over_step = bad.max_overcome_step + 0.01;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

// A column 0.43 m high between the feet's paths, reaching 7 cm into the left one's (and 1 cm
// short of the right one's lateral margin), its front 4 cm beyond the safety margin of the left
// foothold at x = 1.2: the left foot steps beside it,
// and that foothold too is shifted, since the stance leg leans forward over its sole into the
// column's height (SstaOptions::shank_lean); a low column there leaves it where it was.
TEST(Ssta, AStanceLegLeaningTowardsATallObstacleBesideThePathStandsBesideIt) {
  const auto column = [](double top) {
    return Obstacle{13, {Ssv::line({1.415, 0.055, 0.035}, {1.415, 0.055, top - 0.035}, 0.035)}};
  };
  const auto left_y_at = [](const SstaPlan& plan, double x) {
    for (const Footstep& s : plan.footsteps) {
      if (s.swing == Side::kLeft && std::abs(s.target.x - x) < 1e-9) return s.target.y;
    }
    ADD_FAILURE() << "no left foothold at x = " << x;
    return 0.0;
  };
  const Obstacle tall = column(0.43), low = column(0.18);
  const SstaPlan t = plan_ssta(0.0, 3.0, 0.3, std::span(&tall, 1), limits());
  const SstaPlan l = plan_ssta(0.0, 3.0, 0.3, std::span(&low, 1), limits());
  for (const SstaPlan* p : {&t, &l}) {
    ASSERT_EQ(p->obstacles.size(), 1u);
    EXPECT_EQ(p->obstacles[0].decision, ObstacleDecision::kStepBeside);
    EXPECT_NEAR(p->obstacles[0].shift[index(Side::kLeft)], 0.10, 1e-9);
  }
  EXPECT_NEAR(left_y_at(t, 1.2), 0.19, 1e-9);
  EXPECT_NEAR(left_y_at(l, 1.2), 0.09, 1e-9);
  EXPECT_NEAR(left_y_at(t, 1.8), 0.09, 1e-9);  // behind it, beyond the lean
  // Walked with RCA: no contact with the column's SSV.
  const WalkLog log = walk_with_rca(3.0, {tall});
  expect_crossed(log);
  // Without the lean the foothold at x = 1.2 stays on the path and the left shank runs into
  // the column while the right foot swings past it.
  SstaOptions no_lean;
  no_lean.shank_lean = 0.0;
  const WalkLog straight = walk_with_rca(3.0, {tall}, no_lean);
  EXPECT_LT(straight.report.min_clearance_m, 0.0);
  EXPECT_EQ(straight.report.closest_link, "left_shank");
}

namespace {

// The x of the last footholds in front of and first behind an obstacle overcome: where both
// feet stand side by side.
std::array<double, 2> feet_around(const SstaPlan& plan, double x_obstacle) {
  double before = -1e9, after = 1e9;
  for (std::size_t i = 1; i < plan.footsteps.size(); ++i) {
    const double a = plan.footsteps[i - 1].target.x, b = plan.footsteps[i].target.x;
    if (std::abs(a - b) > 1e-9) continue;  // not side by side
    if (b < x_obstacle) before = std::max(before, b);
    if (b > x_obstacle) after = std::min(after, b);
  }
  return {before, after};
}

}  // namespace

// A column 0.30 m high straddled by the feet (both around it, the footholds in front of and
// behind it widened): the left sole's lane reaches the column, so as the right foot passes it
// the left shank leans over it, and the feet in front stand back by the lean from
// SstaOptions::lane_lean_height (0.35 x (0.30 - 0.10) = 0.07 m) instead of the lean over
// a box's top (0.35 x (0.30 - 0.20)). The same column narrowed out of the left lane keeps the
// shallower lean; the footholds behind keep it either way.
TEST(Ssta, AStanceLegInAStraddledObstaclesLaneStandsBackByItsLean) {
  const auto column = [](double y1, double x_back = 1.5) {
    // Vertical capsules of radius 0.04 at x = 1.5 (and x_back), y from -0.04 to y1, 0.30 high.
    std::vector<Ssv> ssvs;
    for (const double x : {1.5, x_back}) {
      ssvs.push_back(Ssv::line({x, 0.0, 0.04}, {x, 0.0, 0.26}, 0.04));
      ssvs.push_back(Ssv::line({x, y1 - 0.04, 0.04}, {x, y1 - 0.04, 0.26}, 0.04));
    }
    return Obstacle{21, ssvs};
  };
  const SstaOptions o;
  const Obstacle in_lane = column(0.12), out_of_lane = column(0.05);
  const SstaPlan a = plan_ssta(0.0, 3.0, 0.3, std::span(&in_lane, 1), limits(), o);
  const SstaPlan b = plan_ssta(0.0, 3.0, 0.3, std::span(&out_of_lane, 1), limits(), o);
  for (const SstaPlan* p : {&a, &b}) {
    ASSERT_EQ(p->obstacles.size(), 1u);
    const ObstaclePlan& op = p->obstacles[0];
    ASSERT_EQ(op.decision, ObstacleDecision::kOvercome) << op.reason;
    EXPECT_EQ(op.swing[0], SwingMode::kAround);
    EXPECT_EQ(op.swing[1], SwingMode::kAround);
  }
  const double x0 = 1.46, shallow = o.shank_lean * (0.30 - o.lean_height),
               steep = o.shank_lean * (0.30 - o.lane_lean_height);
  const double half_sole = 0.5 * limits().foot_length, m = o.safety_margin;
  EXPECT_NEAR(feet_around(a, 1.5)[0], x0 - m - steep - half_sole, 1e-9);
  EXPECT_NEAR(feet_around(b, 1.5)[0], x0 - m - shallow - half_sole, 1e-9);
  EXPECT_NEAR(feet_around(a, 1.5)[1], 1.54 + m + shallow + half_sole, 1e-9);
  EXPECT_NEAR(feet_around(b, 1.5)[1], 1.54 + m + shallow + half_sole, 1e-9);
  // 3.5 cm deeper, the step past it (0.08 + 0.035 + sole + margins + both leans = 0.50 m)
  // exceeds the longest past a straddled obstacle (0.49 m), though not the longest step over
  // one (0.52 m).
  const Obstacle deeper = column(0.12, 1.535);
  const SstaPlan c = plan_ssta(0.0, 3.0, 0.3, std::span(&deeper, 1), limits(), o);
  ASSERT_EQ(c.obstacles.size(), 1u);
  EXPECT_EQ(c.obstacles[0].decision, ObstacleDecision::kTooLarge);
  EXPECT_NE(c.obstacles[0].reason.find("past a straddled obstacle is 0.49 m"), std::string::npos)
      << c.obstacles[0].reason;
  SstaOptions longer = o;
  longer.max_straddle_step = longer.max_overcome_step;
  const SstaPlan d = plan_ssta(0.0, 3.0, 0.3, std::span(&deeper, 1), limits(), longer);
  EXPECT_EQ(d.obstacles[0].decision, ObstacleDecision::kOvercome) << d.obstacles[0].reason;
  // Where obstacles may be passed in several steps (the closed loop's max_straddle_height), a
  // straddle too long for one step is passed in two, not refused: a column 0.10 m into the left
  // path (shifts within max_beside_shift), its step 0.50 m.
  const Obstacle narrower = column(0.10, 1.535);
  SstaOptions in_steps = o;
  in_steps.max_straddle_height = 0.40;
  const SstaPlan e = plan_ssta(0.0, 3.0, 0.3, std::span(&narrower, 1), limits(), o);
  const SstaPlan f = plan_ssta(0.0, 3.0, 0.3, std::span(&narrower, 1), limits(), in_steps);
  EXPECT_EQ(e.obstacles[0].decision, ObstacleDecision::kTooLarge);
  EXPECT_EQ(f.obstacles[0].decision, ObstacleDecision::kOvercome) << f.obstacles[0].reason;
  EXPECT_EQ(f.obstacles[0].passage_steps, 2);
  SstaOptions bad = o;
  bad.max_straddle_step = bad.max_overcome_step + 0.01;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = o;
  bad.lane_lean_height = std::nan("");
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = o;
  bad.lane_lean_height = bad.lean_height + 0.01;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

// A low, wide box over both feet's paths: both feet would step over it, but only one may (the
// trailing foot would rise from behind its stance foot beyond the ankle's range). The foot whose
// shift clears the box the least (the right, 0.12 m, within max_around_shift) goes around it
// instead; a plank across the whole path leaves neither a way around and is too large.
TEST(Ssta, WhenBothFeetWouldStepOverTheOneThatCanGoesAround) {
  // y from -0.11 to 0.325, 0.15 high: the right sole's lane (-0.16..-0.02) plus the 3 cm
  // lateral margin is cleared by 0.12 m, the left's by 0.335 m.
  const Obstacle wide{22, {Ssv::line({1.5, -0.035, 0.075}, {1.5, 0.25, 0.075}, 0.075)}};
  const SstaPlan a = plan_ssta(0.0, 3.0, 0.3, std::span(&wide, 1), limits());
  ASSERT_EQ(a.obstacles.size(), 1u);
  const ObstaclePlan& op = a.obstacles[0];
  ASSERT_EQ(op.decision, ObstacleDecision::kOvercome) << op.reason;
  EXPECT_EQ(op.swing[index(Side::kLeft)], SwingMode::kOver);
  EXPECT_EQ(op.swing[index(Side::kRight)], SwingMode::kAround);
  EXPECT_NEAR(op.shift[index(Side::kRight)], -0.12, 1e-9);
  // Both feet could go around (shifts 0.14 m left, 0.10 m right; neither small, the box not
  // tall): the one with the smaller shift does.
  const Obstacle both{24, {Ssv::line({1.5, -0.015, 0.075}, {1.5, 0.055, 0.075}, 0.075)}};
  const SstaPlan c = plan_ssta(0.0, 3.0, 0.3, std::span(&both, 1), limits());
  ASSERT_EQ(c.obstacles.size(), 1u);
  ASSERT_EQ(c.obstacles[0].decision, ObstacleDecision::kOvercome) << c.obstacles[0].reason;
  EXPECT_EQ(c.obstacles[0].swing[index(Side::kLeft)], SwingMode::kOver);
  EXPECT_EQ(c.obstacles[0].swing[index(Side::kRight)], SwingMode::kAround);
  EXPECT_NEAR(c.obstacles[0].shift[index(Side::kRight)], -0.10, 1e-9);
  const Obstacle plank{23, {Ssv::line({1.5, -0.5, 0.075}, {1.5, 0.5, 0.075}, 0.075)}};
  const SstaPlan b = plan_ssta(0.0, 3.0, 0.3, std::span(&plank, 1), limits());
  ASSERT_EQ(b.obstacles.size(), 1u);
  EXPECT_EQ(b.obstacles[0].decision, ObstacleDecision::kTooLarge);
  EXPECT_NE(b.obstacles[0].reason.find("only one foot steps over"), std::string::npos)
      << b.obstacles[0].reason;
}

namespace {

// The foot that swings first past obstacle 0 of the plan (the first footstep edited for it).
Side first_past(const SstaPlan& plan) {
  for (std::size_t k = 0; k < plan.footsteps.size(); ++k) {
    if (plan.edits[k].obstacle == 0) return plan.footsteps[k].swing;
  }
  ADD_FAILURE() << "no footstep passes the obstacle";
  return Side::kLeft;
}

}  // namespace

// A column 0.30 m high in the right sole's lane only, too wide for the right foot to step
// beside (shift 0.14 m): the right foot goes around it, the left walks past. The foot going
// around swings first, from beside the left foot: trailing the left foot's step past the
// column, it would lift off about 0.5 m behind it, its shank leaning forward over the column
// (the 1000-scene suite's seed 824: RCA held the shank off a 0.36 m rock and the ankle's
// flexion reached its hardware limit). Both parities of the approach's steps.
TEST(Ssta, AFootGoingAroundAnObstacleInItsLaneAloneSwingsFirst) {
  for (const double x : {1.5, 1.8}) {
    const Obstacle column{25, {Ssv::line({x, -0.09, 0.04}, {x, -0.09, 0.26}, 0.04)}};
    const SstaPlan plan = plan_ssta(0.0, 3.5, 0.3, std::span(&column, 1), limits());
    ASSERT_EQ(plan.obstacles.size(), 1u);
    const ObstaclePlan& op = plan.obstacles[0];
    ASSERT_EQ(op.decision, ObstacleDecision::kOvercome) << op.reason;
    EXPECT_EQ(op.swing[index(Side::kRight)], SwingMode::kAround);
    EXPECT_EQ(op.swing[index(Side::kLeft)], SwingMode::kNone);
    EXPECT_EQ(first_past(plan), Side::kRight) << "column at x = " << x;
  }
  const Obstacle column{25, {Ssv::line({1.5, -0.09, 0.04}, {1.5, -0.09, 0.26}, 0.04)}};
  const WalkLog log = walk_with_rca(3.0, {column});
  expect_crossed(log);
}

// A column 0.28 m high between the feet, off-centre (y from -0.13 to 0.04 m): both feet go
// around it, the left by 0.05 m, the right by 0.14 m, and the footholds in front of and
// behind it stand 0.05 m wider. The left foot's swing then keeps to its foothold's line, the
// right one's leaves its line by 0.09 m more, 0.37 m beside the left foot. The foot leaving
// its line the farther swings second, beside the column while behind its stance foot: swinging
// first, it passed the column 0.24 m ahead of the stance foot and 0.37 m beside it, where the
// swing hip's adduction reached its hardware limit (the 1000-scene suite of seed 4001: 4770,
// 4903; the paper's Experiment 2 straddles its prism as wide, the wide swing behind).
TEST(Ssta, OfTwoFeetStraddlingAnObstacleTheOneSwingingWiderGoesSecond) {
  const auto column = [](double x) {
    return Obstacle{26,
                    {Ssv::line({x, -0.09, 0.04}, {x, -0.09, 0.24}, 0.04),
                     Ssv::line({x, 0.0, 0.04}, {x, 0.0, 0.24}, 0.04)}};
  };
  for (const double x : {1.5, 1.8}) {
    const Obstacle o = column(x);
    const SstaPlan plan = plan_ssta(0.0, 3.5, 0.3, std::span(&o, 1), limits());
    ASSERT_EQ(plan.obstacles.size(), 1u);
    const ObstaclePlan& op = plan.obstacles[0];
    ASSERT_EQ(op.decision, ObstacleDecision::kOvercome) << op.reason;
    ASSERT_EQ(op.swing[0], SwingMode::kAround);
    ASSERT_EQ(op.swing[1], SwingMode::kAround);
    EXPECT_NEAR(op.shift[index(Side::kLeft)], 0.05, 1e-9);
    EXPECT_NEAR(op.shift[index(Side::kRight)], -0.14, 1e-9);
    EXPECT_EQ(first_past(plan), Side::kLeft) << "column at x = " << x;
  }
  const WalkLog log = walk_with_rca(3.0, {column(1.5)});
  expect_crossed(log);
}

// Feet that stand a fraction of a millimetre behind where SSTA would stop them before a box
// (committed footsteps left them there) step over it from where they stand: the steps over are
// no longer than from the stop SSTA would choose, so a step at the longest allowed stays
// allowed (the perception suite's seed 97 had SSTA refuse its own step of 0.520459 m).
TEST(Ssta, FeetJustBehindTheStopBeforeABoxStepOverItWithTheDecidedStep) {
  const Obstacle box{5, {Ssv::line({1.5, -0.392, 0.07}, {1.5, -0.042, 0.07}, 0.10)}};
  const SstaPlan fresh = plan_ssta(0.0, 3.0, 0.3, std::span(&box, 1), limits());
  ASSERT_EQ(fresh.obstacles.size(), 1u);
  ASSERT_EQ(fresh.obstacles[0].decision, ObstacleDecision::kOvercome);
  // The stop before it: the feet side by side before the first step over.
  std::size_t first_over = 0;
  while (fresh.edits[first_over].obstacle < 0) ++first_over;
  ASSERT_GE(first_over, 2u);
  const double x_stop = fresh.footsteps[first_over - 1].target.x;
  const double longest = std::abs(fresh.footsteps[first_over].target.x - x_stop);
  for (double behind : {0.0002, 0.0005, 0.0009}) {
    SCOPED_TRACE(behind);
    SstaStart start;
    start.feet = {FootPose{x_stop - behind, 0.09, 0.0}, FootPose{x_stop - behind, -0.09, 0.0}};
    start.next = fresh.footsteps[first_over - 2].swing;
    const SstaPlan p = plan_ssta(start, 3.0, 0.3, std::span(&box, 1), limits());
    std::size_t k = 0;
    while (k < p.edits.size() && p.edits[k].obstacle < 0) ++k;
    ASSERT_LT(k, p.footsteps.size());
    EXPECT_LE(std::abs(p.footsteps[k].target.x - (x_stop - behind)), longest + 1e-12);
    EXPECT_NEAR(p.footsteps[k].target.x, fresh.footsteps[first_over].target.x - behind, 1e-12);
  }
}

// A wall too high to pass: planned from behind its stop, the plan's stop_overrun is zero; from
// feet already inside its safety margin and lean (the model grew towards them), it is how far
// they stand past the stop, and the plan has no footstep forward.
TEST(Ssta, FeetAlreadyPastTheStopBeforeATooLargeObstacleAreMeasured) {
  const Obstacle wall{3,
                      {Ssv::triangle({1.5, -0.6, 0.0}, {1.5, 0.6, 0.0}, {1.5, 0.6, 0.5}, 0.05),
                       Ssv::triangle({1.5, -0.6, 0.0}, {1.5, 0.6, 0.5}, {1.5, -0.6, 0.5}, 0.05)}};
  const SstaPlan fresh = plan_ssta(0.0, 3.0, 0.3, std::span(&wall, 1), limits());
  ASSERT_TRUE(fresh.stops_early);
  EXPECT_DOUBLE_EQ(fresh.stop_overrun, 0.0);
  const double x_stop = fresh.footsteps.back().target.x;
  for (double past : {0.02, 0.06}) {
    SstaStart start;
    start.feet = {FootPose{x_stop + past, 0.09, 0.0}, FootPose{x_stop + past, -0.09, 0.0}};
    const SstaPlan p = plan_ssta(start, 3.0, 0.3, std::span(&wall, 1), limits());
    ASSERT_TRUE(p.stops_early);
    EXPECT_NEAR(p.stop_overrun, past, 1e-9);
    for (const Footstep& f : p.footsteps) EXPECT_LE(f.target.x, x_stop + past + 1e-12);
  }
}

// A re-plan from feet already at an obstacle says it is too large to start from, and marks it.
TEST(Ssta, AnObstacleAtTheStartingFeetIsMarked) {
  const Obstacle at{9, {Ssv::point({0.05, -0.09, 0.05}, 0.05)}};
  const SstaPlan plan = plan_ssta(0.0, 2.0, 0.3, std::span(&at, 1), limits());
  ASSERT_EQ(plan.obstacles.size(), 1u);
  EXPECT_EQ(plan.obstacles[0].decision, ObstacleDecision::kTooLarge);
  EXPECT_TRUE(plan.obstacles[0].at_start);
}

// Feet that stepped over an obstacle whose model then grew back towards them (its far end now
// under their heels) walk on: it lies behind them. One centred ahead of the trailing foot's
// centre, or reaching beyond its toe, still stops them (as above).
TEST(Ssta, AnObstacleBehindTheStartingFeetsCentresIsPassed) {
  SstaStart start;
  start.feet = {FootPose{1.644, 0.09, 0.0}, FootPose{1.644, -0.09, 0.0}};
  start.next = Side::kRight;
  // x 1.285..1.575: 4 cm under the heels (1.534), its centre 0.21 m behind the feet's.
  const Obstacle behind{4, {Ssv::line({1.36, -0.18, 0.05}, {1.50, -0.18, 0.05}, 0.075)}};
  const SstaPlan passed = plan_ssta(start, 3.0, 0.3, std::span(&behind, 1), limits());
  EXPECT_FALSE(passed.stops_early) << passed.stop_reason;
  EXPECT_TRUE(passed.obstacles.empty());
  ASSERT_FALSE(passed.footsteps.empty());
  EXPECT_NEAR(passed.footsteps.back().target.x, 3.0, 1e-9);
  // x 1.485..1.775: its centre (1.63) behind the feet's, but reaching past the toes (1.754).
  const Obstacle past_toe{5, {Ssv::line({1.56, -0.18, 0.05}, {1.70, -0.18, 0.05}, 0.075)}};
  // x 1.565..1.735: ending before the toes, but centred (1.65) ahead of the feet's centres.
  const Obstacle centred{6, {Ssv::line({1.64, -0.18, 0.05}, {1.66, -0.18, 0.05}, 0.075)}};
  for (const Obstacle& o : {past_toe, centred}) {
    const SstaPlan at = plan_ssta(start, 3.0, 0.3, std::span(&o, 1), limits());
    ASSERT_EQ(at.obstacles.size(), 1u) << o.id;
    EXPECT_TRUE(at.obstacles[0].at_start) << o.id;
    EXPECT_TRUE(at.stops_early) << o.id;
  }
}

TEST(Ssta, ObstaclesOutsideThePathChangeNothingAndBadInputIsRefused) {
  const Obstacle aside{5, {Ssv::point({1.0, 1.0, 0.1}, 0.1)}};
  const SstaPlan with = plan_ssta(0.0, 2.0, 0.3, std::span(&aside, 1), limits());
  const SstaPlan without = plan_ssta(0.0, 2.0, 0.3, {}, limits());
  ASSERT_EQ(with.footsteps.size(), without.footsteps.size());
  EXPECT_TRUE(with.obstacles.empty());
  EXPECT_THROW(plan_ssta(0.0, std::nan(""), 0.3, {}, limits()), std::invalid_argument);
  EXPECT_THROW(plan_ssta(0.0, -1.0, 0.3, {}, limits()), std::invalid_argument);
  const Obstacle empty{6, {}};
  EXPECT_THROW(plan_ssta(0.0, 2.0, 0.3, std::span(&empty, 1), limits()), std::invalid_argument);
}

// SSTA decides on the extent of the SSVs along and across the walk: a capsule lying at 45
// degrees beside the path (its lowest y 5 mm beyond the feet's corridor of 0.19 m) is not in
// the way, though the corners of its least-area box, turned with it, would reach 7 mm into the
// corridor.
TEST(Ssta, TheFootprintIsTheExtentOfTheSsvsAlongAndAcrossTheWalk) {
  const double r = 0.03;
  const Obstacle diagonal{31, {Ssv::line({1.4, 0.225, 0.05}, {1.6, 0.425, 0.05}, r)}};
  const geometry::GravityAlignedBox turned = geometry::gravity_aligned_box(diagonal.ssvs_W);
  ASSERT_NEAR(std::abs(turned.yaw), M_PI / 4.0, 1e-6);
  const double corner_y =
      turned.center.y() - 0.5 * (turned.size.x() + turned.size.y()) / std::sqrt(2.0);
  EXPECT_LT(corner_y, 0.19);
  EXPECT_NEAR(geometry::axis_aligned_box(diagonal.ssvs_W).min.y(), 0.195, 1e-12);
  const SstaPlan plan = plan_ssta(0.0, 3.0, 0.3, std::span(&diagonal, 1), limits());
  EXPECT_TRUE(plan.obstacles.empty());
  EXPECT_FALSE(plan.stops_early);
  // Moved 1 cm nearer, it reaches into the corridor and is decided on.
  const Obstacle nearer{32, {Ssv::line({1.4, 0.215, 0.05}, {1.6, 0.415, 0.05}, r)}};
  EXPECT_EQ(plan_ssta(0.0, 3.0, 0.3, std::span(&nearer, 1), limits()).obstacles.size(), 1u);
}

// A swing around a box takes its whole shift at the supporting points where the sole is beside
// the box or its heel less than 3 cm past the box's back, half of it elsewhere (before the box
// too: a toe 1 cm short of its front gets half); the ends stay where they were.
TEST(Ssta, SwingAroundHoldsItsShiftUntilTheHeelIsClearOfTheBoxsBack) {
  const SwingSupportPoints p = make_swing_points(
      Vector6d::Zero(), (Vector6d() << 0.48, 0, 0, 0, 0, 0).finished(), 0.05, 1.2);
  ASSERT_GE(p.w.size(), 4u);
  const double half = 0.11, shift = 0.1;
  const std::size_t first = 1, last = p.w.size() - 2;
  const auto shifted = [&](double x_begin, double x_end) {
    SwingEdit e;
    e.mode = SwingMode::kAround;
    e.shift = shift;
    e.x_begin = x_begin;
    e.x_end = x_end;
    const SwingSupportPoints a = adapt_swing(p, e, 2.0 * half);
    EXPECT_TRUE(a.w.front().isApprox(p.w.front()));
    EXPECT_TRUE(a.w.back().isApprox(p.w.back()));
    std::vector<double> dy;
    for (std::size_t i = 0; i < p.w.size(); ++i) dy.push_back(a.w[i](1) - p.w[i](1));
    return dy;
  };
  const double x_last = p.w[last](0), x_first = p.w[first](0);
  EXPECT_NEAR(shifted(-1.0, x_last - half - 0.01)[last], shift, 1e-12);         // heel 1 cm past
  EXPECT_NEAR(shifted(-1.0, x_last - half - 0.04)[last], 0.5 * shift, 1e-12);   // 4 cm past
  EXPECT_NEAR(shifted(x_first + half + 0.01, 1.0)[first], 0.5 * shift, 1e-12);  // toe short
  EXPECT_NEAR(shifted(x_first + half - 0.01, 1.0)[first], shift, 1e-12);        // toe over
}

TEST(Ssta, SwingOverRisesToTheHeightAndKeepsTheEnds) {
  SwingSupportPoints p = make_swing_points(Vector6d::Zero(), (Vector6d() << 0.48, 0, 0, 0, 0, 0).finished(),
                                           0.05, 1.2);
  SwingEdit e;
  e.mode = SwingMode::kOver;
  e.height = 0.2;
  e.x_begin = 0.14;
  e.x_end = 0.34;
  e.pitch = 0.2;
  const SwingTrajectory t(adapt_swing(p, e, 0.22));
  EXPECT_TRUE(t.points().w.front().isApprox(p.w.front()));
  EXPECT_TRUE(t.points().w.back().isApprox(p.w.back()));
  // Level at the height while any part of the sole is over the box.
  for (double tau = 0; tau <= 1.2; tau += 0.002) {
    Vector6d w;
    t.evaluate(tau, &w, nullptr, nullptr);
    ASSERT_GE(w(2), -1e-12);
    if (w(0) + 0.11 > e.x_begin + 0.02 && w(0) - 0.11 < e.x_end - 0.02) {
      EXPECT_GT(w(2), 0.15) << tau;
    }
  }
}

TEST(Avoidance, AnObstacleAppearingMidSwingIsAvoidedOrReportedNeverNaN) {
  // A low bar appears under the right foot's swing path at 0.05 s into a swing.
  WalkOptions o;
  o.controller = rca_controller_options();
  const std::vector<Footstep> steps = test::footsteps({WalkCommand::walk_steps(1.2, 0.3)}, limits());
  WalkLog plan = walk_footsteps(test::lola(), test::lola_collision(), steps, {}, {}, o);
  double t_swing = -1.0;
  for (const WalkSample& w : plan.samples) {
    if (!w.double_support && w.step == 2) {
      t_swing = w.t;
      break;
    }
  }
  ASSERT_GT(t_swing, 0.0);
  const double x_mid = 0.5 * (steps[0].target.x + steps[2].target.x);
  const Footstep& s2 = steps[2];
  ObstacleEvent e;
  e.t = t_swing + 0.05;
  // Across the right foot's path only (the left foot stands beside it).
  e.obstacle = {9, {Ssv::line({x_mid, s2.target.y - 0.06, 0.0}, {x_mid, s2.target.y + 0.04, 0.0}, 0.02)}};
  o.obstacle_events = {e};
  const WalkLog log = walk_footsteps(test::lola(), test::lola_collision(), steps, {}, {}, o);
  EXPECT_TRUE(log.report.completed) << log.report.stop_reason;
  EXPECT_GT(log.report.max_rca_shift_m[index(Side::kRight)], 1e-3);  // RCA reacted to it
  EXPECT_EQ(log.report.collisions, 0) << "min clearance " << log.report.min_clearance_m << " at "
                                       << log.report.closest_t << " s, "
                                       << log.report.closest_link;
  expect_sane(log);
}

}  // namespace
}  // namespace hurdle::walking
