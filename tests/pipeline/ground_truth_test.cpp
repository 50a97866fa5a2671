// The exact ground-truth check of whole walks (pipeline/ground_truth.hpp) through the built-in
// exp1 scene: pushed into the box without avoidance it reports a collision of a right-leg link
// while the right foot is over the box; with SSTA and RCA it reports no contact and a positive
// true clearance, never below the collision model's SSV clearance (the SSVs enclose the true
// solids and the box). Per-cycle results are cross-checked against the brute-force peer.

#include <gtest/gtest.h>

#include <cstdio>

#include "datasets/ground_truth.hpp"
#include "pipeline/ground_truth.hpp"
#include "pipeline/obstacle_models.hpp"
#include "walking/walk.hpp"
#include "tests/walking/walk_util.hpp"

namespace hurdle::pipeline {
namespace {

using walking::test::lola;
using walking::test::lola_collision;
const datasets::Scene& exp1() {
  static const datasets::Scene s = datasets::builtin_scene("exp1");
  return s;
}

// exp1 walked 2.4 m in 0.3 m steps, as tests/walking/avoidance_test.cpp walks it.
walking::WalkLog exp1_walk(walking::Avoidance avoidance) {
  walking::WalkOptions o;
  o.avoidance = avoidance;
  if (avoidance == walking::Avoidance::kBoth) o.controller = walking::rca_controller_options();
  return walking::run_obstacle_walk(lola(), lola_collision(), 2.4, 0.3, obstacle_models(exp1()), o);
}
const walking::WalkLog& pushed_walk() {
  static const walking::WalkLog log = exp1_walk(walking::Avoidance::kNone);
  return log;
}
const walking::WalkLog& avoiding_walk() {
  static const walking::WalkLog log = exp1_walk(walking::Avoidance::kBoth);
  return log;
}

TEST(GroundTruth, AWalkPushedIntoTheBoxCollidesWithTheRightLegOverTheBox) {
  const walking::WalkLog& log = pushed_walk();
  const GroundTruthReport r = check_ground_truth(exp1(), lola(), lola_collision(), log);
  std::printf(
      "pushed into exp1's box: %d contact cycles in %d events; closest %s - obstacle %s at "
      "t = %.3f s, p_W = (%.3f, %.3f, %.3f)\n",
      r.contact_cycles, r.collisions, r.closest.link.c_str(), r.closest.obstacle.c_str(),
      r.closest.t, r.closest.p_W.x(), r.closest.p_W.y(), r.closest.p_W.z());
  ASSERT_GE(r.collisions, 1);
  EXPECT_GT(r.contact_cycles, 0);
  EXPECT_EQ(r.min_clearance_m, 0.0);
  ASSERT_EQ(r.clearance_m.size(), log.samples.size());
  EXPECT_EQ(r.closest.obstacle_id, 1);
  EXPECT_EQ(r.closest.obstacle, "1");
  EXPECT_EQ(r.closest.link.rfind("right_", 0), 0u) << r.closest.link;
  // The first contact's witness is on the box (8 cm deep at x = 1.2, 35 cm wide at y = -0.217,
  // 16.1 cm high), and the right sole is then over it (within the foot's half length).
  const ContactEvent& first = r.events.front();
  const Eigen::Vector3d p = first.deepest.p_W;
  EXPECT_NEAR(p.x(), 1.2, 0.04 + 1e-6);
  EXPECT_NEAR(p.y(), -0.217, 0.175 + 1e-6);
  EXPECT_GE(p.z(), -1e-6);
  EXPECT_LE(p.z(), 0.161 + 1e-6);
  EXPECT_EQ(first.deepest.link.rfind("right_", 0), 0u) << first.deepest.link;
  std::size_t k = 0;
  while (log.samples[k].t < first.t_begin) ++k;
  const Eigen::Vector3d sole =
      log.samples[k].achieved.X_WF[walking::index(walking::Side::kRight)].translation();
  EXPECT_NEAR(sole.x(), 1.2, 0.04 + 0.11 + 0.02) << "right sole at t = " << first.t_begin;
  // Contact cycles add up over the events.
  int cycles = 0;
  for (const ContactEvent& e : r.events) {
    cycles += e.cycles;
    EXPECT_LE(e.t_begin, e.t_end);
  }
  EXPECT_EQ(cycles, r.contact_cycles);
  EXPECT_EQ(static_cast<int>(r.events.size()), r.collisions);
}

TEST(GroundTruth, Exp1WithSstaAndRcaHasNoContactAndAPositiveClearance) {
  const walking::WalkLog& log = avoiding_walk();
  ASSERT_TRUE(log.report.completed) << log.report.stop_reason;
  const GroundTruthReport r = check_ground_truth(exp1(), lola(), lola_collision(), log);
  std::printf(
      "exp1 with SSTA + RCA: true clearance %.4f m (%s - obstacle %s at t = %.3f s), "
      "collision model's SSV clearance %.4f m; least swing-solid floor clearance %.5f m "
      "(%s at t = %.3f s); %d contact cycles\n",
      r.min_clearance_m, r.closest.link.c_str(), r.closest.obstacle.c_str(), r.closest.t,
      log.report.min_clearance_m, r.min_floor_clearance_m, r.closest_floor.link.c_str(),
      r.closest_floor.t, r.contact_cycles);
  EXPECT_EQ(r.contact_cycles, 0);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_TRUE(r.events.empty());
  EXPECT_GT(r.min_clearance_m, 0.0);
  // The SSVs enclose the true solids and the box: the true clearance is never the smaller.
  EXPECT_GE(r.min_clearance_m, log.report.min_clearance_m - 1e-9);
  EXPECT_GT(r.min_floor_clearance_m, -GroundTruthOptions{}.floor_tolerance);
  EXPECT_EQ(r.closest_floor.obstacle, "floor");
}

// The floor: the avoiding walk lowered by 2 cm as a whole (pelvis and feet alike) has its
// swing solids scrape the floor near every lift-off and touch-down, a contact with "floor";
// lowered in its double supports only, its standing soles under the floor are no contact.
TEST(GroundTruth, ASwingFootBelowTheFloorIsAContactAndAStanceSoleIsNot) {
  walking::WalkLog log = avoiding_walk();
  for (walking::RobotState& s : log.states) s.X_WB.translation().z() -= 0.02;
  const GroundTruthReport r = check_ground_truth(exp1(), lola(), lola_collision(), log);
  EXPECT_GT(r.contact_cycles, 0);
  EXPECT_GE(r.collisions, 1);
  EXPECT_LT(r.min_floor_clearance_m, -0.01);
  EXPECT_EQ(r.closest_floor.obstacle, "floor");
  std::size_t k = 0;
  while (k + 1 < log.samples.size() && log.samples[k].t < r.closest_floor.t - 1e-9) ++k;
  EXPECT_FALSE(log.samples[k].double_support) << "t = " << r.closest_floor.t;
  std::printf("lowered 2 cm: %d contact cycles in %d events; deepest %s, %.4f m, t = %.3f s\n",
              r.contact_cycles, r.collisions, r.closest_floor.link.c_str(), r.min_floor_clearance_m,
              r.closest_floor.t);
  // As walked: no floor contact; lowered by 2 cm in the double supports only (both soles
  // standing 2 cm under the floor, nothing else near it): none either.
  const GroundTruthReport as_walked =
      check_ground_truth(exp1(), lola(), lola_collision(), avoiding_walk());
  EXPECT_EQ(as_walked.contact_cycles, 0);
  walking::WalkLog standing = avoiding_walk();
  int lowered = 0;
  for (std::size_t i = 0; i < standing.states.size(); ++i) {
    if (!standing.samples[i].double_support) continue;
    standing.states[i].X_WB.translation().z() -= 0.02;
    ++lowered;
  }
  ASSERT_GT(lowered, 1000);
  const GroundTruthReport stance = check_ground_truth(exp1(), lola(), lola_collision(), standing);
  EXPECT_EQ(stance.contact_cycles, 0)
      << stance.closest_floor.link << " at t = " << stance.closest_floor.t;
}

TEST(GroundTruth, PerCycleClearanceMatchesTheBruteForcePeer) {
  const walking::WalkLog& log = pushed_walk();
  const GroundTruthReport r = check_ground_truth(exp1(), lola(), lola_collision(), log);
  const datasets::TrueClearance gt(exp1());
  walking::KinematicsData kin(lola());
  int checked = 0;
  for (std::size_t k = 0; k < log.samples.size(); k += 25) {
    std::vector<geometry::ConvexSolid> solids;
    robot_solids(lola(), lola_collision(), log.states[k], kin, solids, nullptr);
    const auto ref = gt.query_brute_force(solids, log.samples[k].t);
    double least = 1e9;
    for (const datasets::SolidClearance& c : ref) least = std::min(least, c.distance);
    ASSERT_NEAR(r.clearance_m[k], least, 1e-9) << "t = " << log.samples[k].t;
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(GroundTruth, InconsistentLogsAndBadOptionsAreRejected) {
  walking::WalkLog log = pushed_walk();
  log.states.pop_back();
  EXPECT_THROW(check_ground_truth(exp1(), lola(), lola_collision(), log), std::invalid_argument);
  GroundTruthOptions o;
  o.foot_bodies[0] = "no_such_foot";
  EXPECT_THROW(check_ground_truth(exp1(), lola(), lola_collision(), pushed_walk(), o),
               std::invalid_argument);
  o = {};
  o.floor_tolerance = NAN;
  EXPECT_THROW(check_ground_truth(exp1(), lola(), lola_collision(), pushed_walk(), o),
               std::invalid_argument);
}

}  // namespace
}  // namespace hurdle::pipeline
