// A whole walk of the kinematic Lola: ten steps on flat ground, judged by its measures;
// and commands the robot cannot follow, which must be refused before it moves.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "tests/walking/walk_util.hpp"
#include "walking/walk.hpp"

namespace hurdle::walking {
namespace {

const WalkLog& ten_steps() {
  static const WalkLog log = run_walk(test::lola(), test::lola_collision(),
                                      {WalkCommand::walk_steps(10 * 0.3, 0.3)}, WalkOptions{});
  return log;
}

TEST(Walk, TenStepsStayBalancedTrackedAndInsideTheLimits) {
  const WalkLog& log = ten_steps();
  const WalkReport& r = log.report;
  ASSERT_TRUE(r.completed) << r.stop_reason;
  EXPECT_GE(r.steps, 10);
  EXPECT_GT(r.min_zmp_margin_m, 0.01);  // the three-mass ZMP stays 1 cm inside the support
  // The whole model's ZMP of the achieved motion (every body a point mass) stays inside too.
  EXPECT_GT(r.min_achieved_zmp_margin_m, 0.0);
  EXPECT_LT(r.max_task_error_m, 1e-3);
  EXPECT_LT(r.max_task_error_rad, 0.01);
  EXPECT_GT(r.min_joint_limit_margin_rad, 0.0);
  EXPECT_GT(r.min_self_distance_m, 0.0);
  EXPECT_LT(r.final_com_speed_mps, 1e-3);
  // The robot got there: the soles end side by side about 3 m ahead.
  const TaskReference& end = log.samples.back().achieved;
  EXPECT_NEAR(end.X_WF[0].translation().x(), 3.0, 0.05);
  EXPECT_NEAR(end.X_WF[1].translation().x(), 3.0, 0.05);
  for (const WalkSample& w : log.samples) {
    for (int f = 0; f < 2; ++f) {
      ASSERT_GT(w.achieved.X_WF[f].translation().z(), -1e-3) << "sole below the floor at " << w.t;
      ASSERT_TRUE(w.achieved.X_WF[f].matrix().allFinite());
    }
  }
  for (const RobotState& s : log.states) ASSERT_TRUE(s.q.allFinite());
}

// The three-mass model comes from the robot model unless the caller says otherwise: with
// WalkOptions::three_mass_from_model off, the walk keeps the caller's CoM height (2 cm lower
// here) instead of overwriting it.
TEST(Walk, TheCallersThreeMassModelIsKeptWhenAskedFor) {
  WalkingOptions from_model;
  set_three_mass_model(test::lola(), from_model);
  WalkOptions own;
  own.pattern = from_model;
  own.pattern.com_height = from_model.com_height - 0.02;
  WalkOptions overwritten = own;
  own.three_mass_from_model = false;
  const auto ideal_com_z = [](const WalkOptions& o) {
    const WalkLog log =
        run_walk(test::lola(), test::lola_collision(), {WalkCommand::walk_steps(2 * 0.3, 0.3)}, o);
    EXPECT_TRUE(log.report.completed) << log.report.stop_reason;
    return log.samples.empty() ? 0.0 : log.samples[log.samples.size() / 2].ideal.p_WCm.z();
  };
  EXPECT_NEAR(ideal_com_z(own), from_model.com_height - 0.02, 2e-3);
  EXPECT_NEAR(ideal_com_z(overwritten), from_model.com_height, 2e-3);
}

TEST(Walk, WritesTheTrajectoryFilesAndReport) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "hurdle_walk_test_output";
  std::filesystem::remove_all(dir);
  write_walk(ten_steps(), test::lola(), dir.string());
  for (const char* f : {"trajectories.csv", "joints.csv", "report.json"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  }
  std::ifstream report(dir / "report.json");
  const std::string text((std::istreambuf_iterator<char>(report)), {});
  for (const char* key : {"max_task_error_m", "max_task_error_rad", "min_self_distance_m",
                          "min_joint_limit_margin_rad", "min_zmp_margin_m", "cycle_time_us"}) {
    EXPECT_THAT(text, ::testing::HasSubstr(key));
  }
  std::ifstream joints(dir / "joints.csv");
  std::string header;
  std::getline(joints, header);
  EXPECT_THAT(header, ::testing::HasSubstr("left_knee"));
  std::size_t rows = 0;
  for (std::string line; std::getline(joints, line);) ++rows;
  EXPECT_EQ(rows, ten_steps().states.size());
  std::filesystem::remove_all(dir);
}

void expect_refused(const WalkCommand& command, const std::string& fragment) {
  try {
    run_walk(test::lola(), test::lola_collision(), {command}, WalkOptions{});
    ADD_FAILURE() << "accepted; expected an error containing " << fragment;
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr(fragment));
  }
}

TEST(Walk, RefusesCommandsTheRobotCannotFollow) {
  WalkCommand high = WalkCommand::walk_steps(1.0, 0.3);
  high.step_height = 0.6;
  expect_refused(high, "height");
  expect_refused(WalkCommand::walk(1.0, 5.0), "velocity");
  expect_refused(WalkCommand::walk_steps(std::nan(""), 0.3), "nan");
  WalkCommand fast = WalkCommand::walk_steps(1.0, 0.3);
  fast.step_time = -1.0;
  expect_refused(fast, "time");
}

TEST(Walk, AStepBeyondTheLegsReachStopsTheRobotSafely) {
  // Allow the planner a step the legs cannot reach at this CoM height: the controller's task
  // error grows as the front knee straightens, and the walk stops before it diverges.
  WalkOptions options;
  options.limits.max_step_length = 1.0;
  const WalkLog log =
      run_walk(test::lola(), test::lola_collision(), {WalkCommand::walk_steps(1.8, 0.9)}, options);
  EXPECT_FALSE(log.report.completed);
  EXPECT_THAT(log.report.stop_reason, ::testing::HasSubstr("reach"));
  EXPECT_LE(log.report.max_task_error_m, 2 * options.stop_task_error);
  for (const RobotState& s : log.states) ASSERT_TRUE(s.q.allFinite());
  for (const WalkSample& w : log.samples) ASSERT_TRUE(w.achieved.p_WCm.allFinite());
}

}  // namespace
}  // namespace hurdle::walking
