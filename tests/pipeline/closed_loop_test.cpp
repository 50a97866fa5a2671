// The closed loop from the head camera to the feet: the paper's two experiments and the course
// walked with perception in the loop make the decisions the true obstacles give and touch
// nothing (ground truth); dropped and blank frames still end without contact; a recorded
// dataset walks through what it saw.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <utility>

#include "datasets/scene.hpp"
#include "datasets/synth.hpp"
#include "geometry/bounding_box.hpp"
#include "pipeline/closed_loop.hpp"
#include "pipeline/evaluation.hpp"
#include "tests/walking/walk_util.hpp"

namespace hurdle::pipeline {
namespace {

namespace test = walking::test;

// Sanitizer builds run about ten times slower: fewer frames there.
#if defined(HURDLE_SANITIZED)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

// The Kinect's 320x240 depth mode (a quarter of the rays to cast), the detector sampling every
// pixel: the same grid as every second pixel at 640x480.
ClosedLoopOptions qvga() {
  ClosedLoopOptions o;
  o.use_kinect_qvga();
  return o;
}

ClosedLoopResult walk(const std::string& scene, double rate_hz, ClosedLoopOptions o = qvga()) {
  o.camera_rate_hz = kSanitized ? std::min(rate_hz, 10.0) : rate_hz;
  return run_closed_loop(datasets::builtin_scene(scene), test::lola(), test::lola_collision(), o);
}

TEST(ClosedLoop, HeadCameraLooksAheadAndDownInTheRenderOpticalFrame) {
  walking::RobotState s;
  s.q = walking::nominal_posture(test::lola());
  walking::KinematicsData kin(test::lola());
  walking::forward_kinematics(test::lola(), s, kin);
  const Eigen::Isometry3d X_WC = head_camera_pose(test::lola(), kin);
  const Eigen::Vector3d z = X_WC.linear().col(2), x = X_WC.linear().col(0);
  // z forward (+x of W) and 33 degrees down, x to the right (-y of W), y down.
  EXPECT_NEAR(std::atan2(-z.z(), z.x()) * 180.0 / M_PI, 33.0, 1.0);
  EXPECT_NEAR(z.y(), 0.0, 1e-9);
  EXPECT_NEAR(x.y(), -1.0, 1e-9);
  EXPECT_LT(X_WC.linear().col(1).z(), 0.0);
}

#if !defined(HURDLE_SANITIZED)
void expect_walked_through_without_contact(const ClosedLoopResult& r) {
  const walking::WalkReport& w = r.log.report;
  EXPECT_TRUE(w.completed) << w.stop_reason;
  EXPECT_TRUE(w.reached_goal) << w.ssta_stop_reason;
  ASSERT_TRUE(r.truth_checked);
  EXPECT_EQ(r.truth.contact_cycles, 0)
      << "least true clearance " << r.truth.min_clearance_m << " m, " << r.truth.closest.link;
  EXPECT_EQ(w.contact_cycles, 0);
  EXPECT_GT(r.frames, 10);
  EXPECT_FALSE(r.decisions.empty());
  for (const DecisionComparison& d : r.decisions) {
    // The decision (beside, overcome, too large); the feet's swings may differ where the
    // perceived SSVs' margins make a foot's path overlap that the true box misses.
    EXPECT_TRUE(d.same) << "obstacle " << d.scene_id << ": perceived " << d.perceived << ", true "
                        << d.truth;
  }
  EXPECT_TRUE(r.decisions_match);
  for (const walking::RobotState& s : r.log.states) ASSERT_TRUE(s.q.allFinite());
  // SSTA re-plans within the paper's budget of 10 control cycles (20 ms).
  EXPECT_GT(r.replan.count, 0);
  EXPECT_LT(r.replan.max_ms, 20.0);
}

// Under the sanitizers the faults test below walks exp1 through perception (all faults at once).
TEST(ClosedLoop, Exp1WithPerceptionDecidesAsTheTrueObstacleAndTouchesNothing) {
  const ClosedLoopResult r = walk("exp1", 15.0);
  expect_walked_through_without_contact(r);
  EXPECT_FALSE(r.perceived.obstacles.empty());
  EXPECT_FALSE(r.perceived.cloud_W.empty());
}

// The x range of an obstacle's perceived SSVs, in W.
std::pair<double, double> perceived_x_range(const ClosedLoopResult& r, double near_x) {
  for (const PerceivedObstacle& p : r.perceived.obstacles) {
    const geometry::AxisAlignedBox b = geometry::axis_aligned_box(p.ssvs_W);
    if (std::abs(0.5 * (b.min.x() + b.max.x()) - near_x) < 0.4) return {b.min.x(), b.max.x()};
  }
  return {0.0, 0.0};
}

// exp2's prism (x 1.155..1.245, 0.30 m high) seen by the head camera: its sides are edge-on
// and drop out, and the space behind its ridge is hidden from every view the walk gives. The
// closed loop's tracker keeps what no view saw past (TrackerOptions::carve_unseen), so the model
// reaches behind the prism, too deep to step past at once; between the feet paths the feet
// pass it in steps, the legs straddling it (SstaOptions::max_straddle_height), without contact.
TEST(ClosedLoop, Exp2WithPerceptionPassesThePrismInStepsBetweenTheFeetWithoutContact) {
  const ClosedLoopResult r = walk("exp2", 10.0);
  expect_walked_through_without_contact(r);
  const auto [x0, x1] = perceived_x_range(r, 1.2);
  EXPECT_LT(x0, 1.155);
  EXPECT_GT(x1, 1.245);
  ASSERT_FALSE(r.log.obstacles.empty());
  const walking::ObstaclePlan& plan = r.log.obstacles.back();
  EXPECT_EQ(plan.decision, walking::ObstacleDecision::kOvercome);
  EXPECT_GE(plan.passage_steps, 2);
  EXPECT_TRUE(r.log.report.completed)
      << r.log.report.stop_reason;  // no joint at its hardware limit

  // Without straddling the model is too deep for one step around it: a safe stop in front.
  ClosedLoopOptions no_straddle = qvga();
  no_straddle.walk.ssta.max_straddle_height = 0.0;
  const ClosedLoopResult s = walk("exp2", 10.0, no_straddle);
  ASSERT_TRUE(s.truth_checked);
  EXPECT_EQ(s.truth.contact_cycles, 0) << s.truth.closest.link;
  EXPECT_TRUE(s.log.report.completed) << s.log.report.stop_reason;
  EXPECT_FALSE(s.log.report.reached_goal);
  EXPECT_THAT(s.log.report.ssta_stop_reason, testing::HasSubstr("too deep"));
  for (const walking::Footstep& f : s.log.footsteps) EXPECT_LT(f.target.x + 0.11, 1.155);

  // Without carving the views near the prism, whose dropouts run into the image border, cut
  // its model down to the front face (the swing around that lands on the prism's back edge).
  ClosedLoopOptions newest_view = qvga();
  newest_view.tracker.carve_unseen = false;
  newest_view.gaze = false;       // the head held at its tilt, as the views above were taken
  newest_view.max_time_s = 11.0;  // the model is made before the prism is reached
  const ClosedLoopResult n = walk("exp2", 10.0, newest_view);
  EXPECT_LT(perceived_x_range(n, 1.2).second, 1.245) << "the front face only";
}

// The course at 10 Hz: exp1's box is stepped over as on the true geometry. The prism, seen
// from afar for longer, is modelled as deep as the space behind it no view has yet seen past:
// whether the near views carve it in time for the legs to straddle it turns on centimetres of
// the model (measured: passed at 10 and 30 Hz, stopped for at 15 and 20 Hz). Either way without
// contact, and a stop is a safe one in front of it.
TEST(ClosedLoop, CourseWithPerceptionAt10HzCrossesTheBoxAndPassesOrStopsSafelyBeforeThePrism) {
  const ClosedLoopResult r = walk("course", 10.0);
  const walking::WalkReport& w = r.log.report;
  ASSERT_TRUE(r.truth_checked);
  EXPECT_EQ(r.truth.contact_cycles, 0) << r.truth.closest.link;
  EXPECT_TRUE(w.completed) << w.stop_reason;
  ASSERT_EQ(r.decisions.size(), 2u);
  for (const DecisionComparison& d : r.decisions) {
    if (d.scene_id == 1) {
      EXPECT_TRUE(d.same) << "the box: " << d.perceived << " | " << d.truth;
    }
  }
  EXPECT_GT(r.log.footsteps.back().target.x, 1.4);  // past the box
  if (w.reached_goal) {
    for (const DecisionComparison& d : r.decisions) {
      EXPECT_TRUE(d.same) << d.scene_id << ": " << d.perceived << " | " << d.truth;
    }
  } else {
    EXPECT_THAT(w.ssta_stop_reason, testing::HasSubstr("too deep"));
    for (const walking::Footstep& f : r.log.footsteps) EXPECT_LT(f.target.x + 0.11, 2.755);
  }
  std::printf("course at 10 Hz: %s, true clearance %.4f m\n",
              w.reached_goal ? "both passed" : ("stopped: " + w.ssta_stop_reason).c_str(),
              r.truth.min_clearance_m);
}

// The course at 30 Hz (the sensor's rate), the head looking down at what is near
// (ClosedLoopOptions::gaze): the box is stepped over and, from the near views the gaze gives,
// the prism's model shrinks enough for the legs to straddle it; both passed without contact.
// With the head held at its tilt the prism's model stays too deep for longer; the robot stops
// in front of it, marks time and crosses once the model lets it (before
// the unbegun footsteps were taken back on such a stop, it walked into the margin and stood).
TEST(ClosedLoop, CourseWithPerceptionAt30HzCrossesBothObstaclesLookingDownAtThem) {
  if (kSanitized) GTEST_SKIP() << "30 Hz frames along the whole course: Release builds only";
  const ClosedLoopResult r = walk("course", 30.0);
  expect_walked_through_without_contact(r);
  ASSERT_EQ(r.decisions.size(), 2u);
  for (const DecisionComparison& d : r.decisions) {
    EXPECT_TRUE(d.same) << d.scene_id << ": " << d.perceived << " | " << d.truth;
  }
  // The head tilted below its held angle on the way (it looked down at the obstacles).
  const int j = test::lola().joint_index("head_tilt");
  double lowest = 0.0;
  for (const walking::RobotState& s : r.log.states) lowest = std::min(lowest, s.q[j]);
  EXPECT_LT(lowest, qvga().head_tilt - 0.2);

  ClosedLoopOptions fixed = qvga();
  fixed.gaze = false;
  const ClosedLoopResult h = walk("course", 30.0, fixed);
  ASSERT_TRUE(h.truth_checked);
  EXPECT_EQ(h.truth.contact_cycles, 0) << h.truth.closest.link;
  EXPECT_TRUE(h.log.report.reached_goal) << h.log.report.ssta_stop_reason;
  ASSERT_EQ(h.decisions.size(), 2u);
  for (const DecisionComparison& d : h.decisions) {
    EXPECT_TRUE(d.same) << d.scene_id << ": " << d.perceived << " | " << d.truth;
  }
}

// A 0.28 m sphere beside the path (the perception suite's seed 36): every frame's dropouts
// around its outline fill rays that run far behind it, and with only the newest frame's kept
// its model reaches into the path, too deep to pass. Keeping a new unseen point only where
// none of the last 30 views saw past it (TrackerOptions::carve_views, the closed loop's
// default) leaves what no view saw: the robot walks past it as on the true geometry.
TEST(ClosedLoop, ASphereBesideThePathIsWalkedPastOnceRecentViewsCarveItsDropouts) {
  if (kSanitized) GTEST_SKIP() << "two perceived walks of 15 s: Release builds only";
  ClosedLoopOptions o = EvalOptions::default_closed_loop();
  o.seed = 36;
  const datasets::Scene scene = evaluation_scene(36);
  const ClosedLoopResult r = run_closed_loop(scene, test::lola(), test::lola_collision(), o);
  ASSERT_TRUE(r.truth_checked);
  EXPECT_EQ(r.truth.contact_cycles, 0) << r.truth.closest.link;
  EXPECT_TRUE(r.log.report.completed) << r.log.report.stop_reason;
  EXPECT_TRUE(r.log.report.reached_goal) << r.log.report.ssta_stop_reason;

  o.tracker.carve_views = 0;
  const ClosedLoopResult n = run_closed_loop(scene, test::lola(), test::lola_collision(), o);
  ASSERT_TRUE(n.truth_checked);
  EXPECT_EQ(n.truth.contact_cycles, 0) << n.truth.closest.link;
  EXPECT_TRUE(n.log.report.completed) << n.log.report.stop_reason;
  EXPECT_FALSE(n.log.report.reached_goal);
  EXPECT_THAT(n.log.report.ssta_stop_reason, testing::HasSubstr("too large"));
}

// The gaze's aim: the head held at its tilt with nothing near; tilted down, within its lowest
// tilt, as an obstacle comes nearer; back up once the camera has passed it.
TEST(ClosedLoop, TheGazeTiltsTheHeadDownAtTheNearestObstacleAhead) {
  walking::RobotState s;
  s.q = walking::nominal_posture(test::lola());
  const int j = test::lola().joint_index("head_tilt");
  const ClosedLoopOptions o = qvga();
  s.q[j] = o.head_tilt;
  walking::KinematicsData kin(test::lola());
  walking::forward_kinematics(test::lola(), s, kin);
  const Eigen::Isometry3d X_WC = head_camera_pose(test::lola(), kin);
  const double cam_x = X_WC.translation().x();
  const auto box_at = [](double x0, double y) {
    geometry::GravityAlignedBox b;
    b.center = Eigen::Vector3d(x0 + 0.05, y, 0.1);
    b.size = Eigen::Vector3d(0.1, 0.3, 0.2);
    return b;
  };
  EXPECT_DOUBLE_EQ(gaze_tilt(X_WC, o.head_tilt, o.intrinsics, {}, o), o.head_tilt);
  double previous = o.head_tilt;
  for (const double ahead : {1.2, 0.8, 0.5, 0.3, 0.1}) {
    const std::vector<geometry::GravityAlignedBox> boxes{box_at(cam_x + ahead, 0.0)};
    const double tilt = gaze_tilt(X_WC, o.head_tilt, o.intrinsics, boxes, o);
    EXPECT_LE(tilt, previous + 1e-12) << ahead;
    EXPECT_GE(tilt, o.gaze_lowest_tilt) << ahead;
    previous = tilt;
    // Where the head is tilted already, the aim is about the same (the camera, 0.1 m from the
    // tilt axis, moves with the head: within 0.02 rad).
    walking::RobotState t = s;
    t.q[j] = tilt;
    walking::KinematicsData k2(test::lola());
    walking::forward_kinematics(test::lola(), t, k2);
    EXPECT_NEAR(gaze_tilt(head_camera_pose(test::lola(), k2), tilt, o.intrinsics, boxes, o), tilt,
                0.02)
        << ahead;
  }
  EXPECT_LT(previous, o.head_tilt - 0.3);  // 10 cm ahead: looking far down
  // Behind the camera, or beside the path: not looked at.
  const std::vector<geometry::GravityAlignedBox> behind{box_at(cam_x - 0.3, 0.0)};
  const std::vector<geometry::GravityAlignedBox> beside{box_at(cam_x + 0.5, 1.5)};
  EXPECT_DOUBLE_EQ(gaze_tilt(X_WC, o.head_tilt, o.intrinsics, behind, o), o.head_tilt);
  EXPECT_DOUBLE_EQ(gaze_tilt(X_WC, o.head_tilt, o.intrinsics, beside, o), o.head_tilt);
}

// exp1's box (0.08 x 0.35 x 0.161 m) sliding across the path 1.8 m ahead, from 0.6 m left of
// exp1's place, the camera (15 Hz) seeing it move: at 0.2 m/s it has crossed before the robot
// gets there and the robot walks on behind it; at 0.1 m/s it lies across both feet's paths when
// the robot arrives, its tracked model smeared along its motion, and the robot stops before it.
// The true geometry is touched in neither.
TEST(ClosedLoop, AnObstacleCrossingThePathIsWalkedBehindOrStoppedForWithoutContact) {
  const auto crossing = [](double speed) {
    datasets::Scene scene;
    scene.name = "crossing";
    datasets::SceneObstacle o;
    o.id = 1;
    o.shape.kind = datasets::ShapeKind::kBox;
    o.shape.size = {0.08, 0.35, 0.161};
    o.shape.mesh_O = datasets::shape_mesh(o.shape.kind, o.shape.size);
    o.X_WO.translation() = Eigen::Vector3d(1.8, -0.217 + 0.6, 0.0);
    o.v_W = Eigen::Vector3d(0.0, -speed, 0.0);
    scene.obstacles.push_back(o);
    ClosedLoopOptions options = qvga();
    options.camera_rate_hz = 15.0;
    options.distance = 2.7;
    return run_closed_loop(scene, test::lola(), test::lola_collision(), options);
  };
  const ClosedLoopResult fast = crossing(0.2);
  ASSERT_TRUE(fast.truth_checked);
  EXPECT_EQ(fast.truth.contact_cycles, 0) << fast.truth.closest.link;
  EXPECT_TRUE(fast.log.report.completed) << fast.log.report.stop_reason;
  EXPECT_TRUE(fast.log.report.reached_goal) << fast.log.report.ssta_stop_reason;
  const ClosedLoopResult slow = crossing(0.1);
  ASSERT_TRUE(slow.truth_checked);
  EXPECT_EQ(slow.truth.contact_cycles, 0) << slow.truth.closest.link;
  EXPECT_GT(slow.truth.min_clearance_m, 0.05);
  EXPECT_TRUE(slow.log.report.completed) << slow.log.report.stop_reason;
  EXPECT_FALSE(slow.log.report.reached_goal);
  EXPECT_THAT(slow.log.report.ssta_stop_reason, testing::HasSubstr("too large"));
  for (const walking::WalkSample& w : slow.log.samples) {
    ASSERT_TRUE(w.achieved.p_WCm.allFinite()) << w.t;
  }
}
#endif

TEST(ClosedLoop, HalfTheFramesDroppedAndBlankFramesStillEndWithoutContact) {
  ClosedLoopOptions o = qvga();
  o.drop_probability = 0.5;
  o.blank_every = 4;
  const ClosedLoopResult r = walk("exp1", 15.0, o);
  EXPECT_GT(r.frames_dropped, 0);
  EXPECT_GT(r.frames_blank, 0);
  ASSERT_TRUE(r.truth_checked);
  EXPECT_EQ(r.truth.contact_cycles, 0) << r.truth.closest.link;
  const walking::WalkReport& w = r.log.report;
  // Crossed, or stopped safely with a reason.
  EXPECT_TRUE(w.reached_goal || !w.ssta_stop_reason.empty());
  for (const walking::RobotState& s : r.log.states) ASSERT_TRUE(s.q.allFinite());
}

// The other faults, each alone (under the sanitizers all at once): three times the sensor's
// depth noise, bursts of flying pixels, updates arriving 0.3 s late.
TEST(ClosedLoop, NoisierFramesFlyingPixelBurstsAndLateUpdatesStillEndWithoutContact) {
  std::vector<std::pair<const char*, ClosedLoopOptions>> faults;
  ClosedLoopOptions noise = qvga(), burst = qvga(), late = qvga(), all = qvga();
  noise.noise_scale = 3.0;
  burst.burst_every = 3;
  burst.burst_fraction = 0.05;
  late.late_probability = 0.5;
  late.late_s = 0.3;
  all.noise_scale = 3.0;
  all.burst_every = 3;
  all.late_probability = 0.5;
  if (kSanitized) {
    faults = {{"all", all}};
  } else {
    faults = {{"noise x3", noise}, {"flying-pixel bursts", burst}, {"late updates", late}};
  }
  for (const auto& [name, o] : faults) {
    const ClosedLoopResult r = walk("exp1", 15.0, o);
    ASSERT_TRUE(r.truth_checked) << name;
    const walking::WalkReport& w = r.log.report;
    std::printf(
        "  %s: %s, %d frames (%d with a burst), %d updates late, true clearance %.4f m, "
        "%d contact cycles\n",
        name, w.reached_goal ? "crossed" : ("stopped: " + w.ssta_stop_reason).c_str(), r.frames,
        r.frames_burst, r.updates_late, r.truth.min_clearance_m, r.truth.contact_cycles);
    EXPECT_EQ(r.truth.contact_cycles, 0) << name << ": " << r.truth.closest.link;
    EXPECT_TRUE(w.reached_goal || !w.ssta_stop_reason.empty()) << name;
    for (const walking::RobotState& s : r.log.states) ASSERT_TRUE(s.q.allFinite()) << name;
    if (o.late_probability > 0.0) {
      EXPECT_GT(r.updates_late, 0) << name;
    }
    if (o.burst_every > 0) {  // the bursts reached perception: about every third frame
      EXPECT_GE(r.frames_burst, r.frames / o.burst_every - 1) << name;
      EXPECT_LE(r.frames_burst, r.frames / o.burst_every + 1) << name;
    } else {
      EXPECT_EQ(r.frames_burst, 0) << name;
    }
  }
}

TEST(ClosedLoop, ARecordedDatasetIsWalkedThroughWhatItSaw) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "hurdle_closed_loop_dataset";
  std::filesystem::remove_all(dir);
  datasets::SynthOptions s;
  s.scene = "exp1";
  s.out = dir;
  s.frames = kSanitized ? 8 : 30;
  s.noise = true;
  datasets::synthesize(s);
  const ClosedLoopResult r =
      run_dataset_walk(dir, test::lola(), test::lola_collision(), ClosedLoopOptions{});
  EXPECT_THAT(r.mode, ::testing::HasSubstr("open loop"));
  EXPECT_EQ(r.frames, s.frames);
  ASSERT_TRUE(r.truth_checked);
  EXPECT_EQ(r.truth.contact_cycles, 0);
  EXPECT_TRUE(r.decisions_match) << (r.decisions.empty() ? "no decision"
                                                         : r.decisions[0].perceived);
  std::filesystem::remove_all(dir);
}

TEST(ClosedLoop, RefusesBadOptions) {
  ClosedLoopOptions o = qvga();
  o.camera_rate_hz = 0.0;
  EXPECT_THROW(walk("exp1", 0.0, o), std::invalid_argument);
  o = qvga();
  o.noise_scale = -1.0;
  EXPECT_THROW(walk("exp1", 0.0, o), std::invalid_argument);
  o = qvga();
  o.burst_every = -2;
  EXPECT_THROW(walk("exp1", 0.0, o), std::invalid_argument);
  o = qvga();
  o.late_probability = 1.5;
  EXPECT_THROW(walk("exp1", 0.0, o), std::invalid_argument);
  o = qvga();
  o.drop_probability = 2.0;
  EXPECT_THROW(walk("exp1", 30.0, o), std::invalid_argument);
  o = qvga();
  o.gaze_lowest_tilt = -0.95;  // within validate()'s range, beyond lola's head_tilt limit
  EXPECT_THROW(walk("exp1", 30.0, o), std::invalid_argument);
  o = qvga();
  o.gaze_lowest_tilt = o.head_tilt + 0.1;  // above the held tilt
  EXPECT_THROW(walk("exp1", 30.0, o), std::invalid_argument);
}

}  // namespace
}  // namespace hurdle::pipeline
