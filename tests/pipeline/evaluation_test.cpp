// The random-suite evaluation: its scenes, the passable rule at its edges, the enclosing models
// of its shapes, a seeded suite walked end to end, and the summary's JSON, shards and merge.

#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "datasets/embree_scene.hpp"
#include "geometry/distance.hpp"
#include "pipeline/evaluation.hpp"
#include "tests/walking/walk_util.hpp"

namespace hurdle::pipeline {
namespace {

#if defined(HURDLE_SANITIZED)
constexpr int kSuiteScenes = 4;  // the sanitizer build checks memory, not the statistics
constexpr bool kSanitized = true;
#else
constexpr int kSuiteScenes = 30;
constexpr bool kSanitized = false;
#endif

struct Robot {
  const walking::RobotModel& model = walking::test::lola();
  const walking::CollisionModel& collision = walking::test::lola_collision();
};
const Robot& robot() {
  static const Robot r;
  return r;
}

datasets::Scene one_box(const Eigen::Vector3d& size, const Eigen::Vector3d& at) {
  datasets::Scene s;
  s.name = "box";
  datasets::SceneObstacle o;
  o.id = 1;
  o.shape.kind = datasets::ShapeKind::kBox;
  o.shape.size = size;
  o.shape.mesh_O = datasets::shape_mesh(o.shape.kind, size);
  o.X_WO.translation() = at;
  s.obstacles.push_back(o);
  return s;
}

Label label_of(const datasets::Scene& s) {
  const walking::WalkOptions w;
  return label_passable(s, 2.5, 0.3, w.limits, w.ssta, 0.02).label;
}

TEST(Evaluation, ScenesAreSeededAndOfEveryShape) {
  std::set<datasets::ShapeKind> kinds;
  for (unsigned seed = 1; seed <= 60; ++seed) {
    const datasets::Scene a = evaluation_scene(seed), b = evaluation_scene(seed);
    ASSERT_GE(a.obstacles.size(), 1u);
    ASSERT_LE(a.obstacles.size(), 3u);
    ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
    for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
      EXPECT_EQ(a.obstacles[i].shape.mesh_O.vertices, b.obstacles[i].shape.mesh_O.vertices);
      kinds.insert(a.obstacles[i].shape.kind);
    }
  }
  EXPECT_EQ(kinds.size(), 5u) << "box, prism, cylinder, sphere and mesh";
}

// hurdle synth writes a scene's file beside its frames (and hurdle run --dataset reads it):
// a suite scene's rock, made in memory, is written into it and reads back as it was.
TEST(Evaluation, ScenesWithRocksRoundTripThroughTheSceneFile) {
  int rocks = 0;
  for (unsigned seed = 1; seed <= 60; ++seed) {
    const datasets::Scene a = evaluation_scene(seed);
    const datasets::Scene b = datasets::parse_scene(datasets::scene_to_json(a), "eval", ".");
    ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
    for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
      rocks += a.obstacles[i].shape.kind == datasets::ShapeKind::kMesh;
      EXPECT_EQ(a.obstacles[i].shape.mesh_O.vertices, b.obstacles[i].shape.mesh_O.vertices);
      EXPECT_EQ(a.obstacles[i].shape.mesh_O.triangles, b.obstacles[i].shape.mesh_O.triangles);
      EXPECT_LE((a.obstacles[i].X_WO.matrix() - b.obstacles[i].X_WO.matrix()).norm(), 1e-12);
    }
  }
  EXPECT_GT(rocks, 0);
}

// The walk meets the models, the label the truth: the models must hold every point of the true
// surfaces (area-uniform samples from Embree, not only the vertices: a layered box's faces lie
// between its slabs' SSVs).
TEST(Evaluation, ModelsEncloseTheTrueSurfaces) {
  int checked = 0;
  for (unsigned seed = 1; seed <= 25; ++seed) {
    const datasets::Scene scene = evaluation_scene(seed);
    const datasets::EmbreeScene embree(scene);
    for (const datasets::SceneObstacle& o : scene.obstacles) {
      const walking::Obstacle m = obstacle_model(o, 0.0, ObstacleModelKind::kEnclosing);
      for (const Eigen::Vector3d& p : embree.surface_samples(o.id, 4000.0, seed)) {
        double d = 1e9;
        for (const geometry::Ssv& s : m.ssvs_W) {
          d = std::min(d, geometry::distance(geometry::Ssv::point(p, 0.0), s).distance);
        }
        ASSERT_LE(d, 1e-9) << "seed " << seed << ", " << to_string(o.shape.kind);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 10000);
}

// At exp1's place (covering the right foot's path, overlapping the left's by 3.8 cm) an 8 cm
// deep box is stepped over by the right foot while the left goes around: up to a top of
// SstaOptions::max_over_height (0.26 m); within the 2 cm margin of it the label is marginal.
TEST(Evaluation, PassableRuleAtItsEdges) {
  const Eigen::Vector3d at(1.2, -0.217, 0.0);
  EXPECT_EQ(label_of(one_box({0.08, 0.35, 0.22}, at)), Label::kPassable);
  EXPECT_EQ(label_of(one_box({0.08, 0.35, 0.25}, at)), Label::kMarginal);
  EXPECT_EQ(label_of(one_box({0.08, 0.35, 0.27}, at)), Label::kImpassable);
  // Too deep: the step over it would exceed SstaOptions::max_overcome_step.
  EXPECT_EQ(label_of(one_box({0.40, 0.35, 0.05}, at)), Label::kImpassable);
  // Off the path: nothing to do.
  EXPECT_EQ(label_of(one_box({0.30, 0.30, 0.60}, {1.2, 0.6, 0.0})), Label::kPassable);
  // A plank across both feet's paths: only one foot steps over an obstacle.
  EXPECT_EQ(label_of(one_box({0.04, 0.80, 0.03}, {1.2, 0.0, 0.0})), Label::kImpassable);
}

// The two scenes of the 1000-scene suite (seed 1) that collided before SSTA kept the limits
// measured on them, checked against the true geometry: seed 142's 24.5 cm box would need the
// longest step (0.52 m), over which the highest top is 0.25 m, so the robot stops before it;
// seed 664's stance foot in front of a 0.39 m cylinder stands beside it and the shank clears it.
TEST(Evaluation, TheSuitesFormerCollisionsStopSafelyOrCross) {
  const EvalOptions options;
  const SceneResult box = evaluate_scene(evaluation_scene(142), 142, robot().model,
                                         robot().collision, options);
  EXPECT_EQ(box.outcome, Outcome::kStoppedSafely) << box.reason;
  EXPECT_NE(box.reason.find("on a 0.52 m step is 0.24 m"), std::string::npos) << box.reason;
  EXPECT_EQ(box.failing_obstacle, 1);
  EXPECT_GT(box.min_clearance_m, 0.0);
  const SceneResult column = evaluate_scene(evaluation_scene(664), 664, robot().model,
                                            robot().collision, options);
  EXPECT_EQ(column.outcome, Outcome::kCrossed) << column.reason;
  EXPECT_EQ(column.contact_cycles, 0);
  EXPECT_GT(column.min_clearance_m, 0.005);
  // Untuned suites (seeds 2001 and 3001): stance shanks leaning over an obstacle in their
  // lane while the other foot passes it (2646 and 2709 straddled, 2151 beside a foot going
  // over), and a 0.52 m step over a prism's 0.248 m model (3989). Each touched before.
  for (const unsigned seed : {2646u, 2709u, 2151u, 3989u}) {
    const SceneResult r = evaluate_scene(evaluation_scene(seed), seed, robot().model,
                                         robot().collision, options);
    EXPECT_TRUE(r.outcome == Outcome::kCrossed || r.outcome == Outcome::kStoppedSafely)
        << seed << ": " << r.reason;
    EXPECT_EQ(r.contact_cycles, 0) << seed;
    EXPECT_GT(r.min_clearance_m, 0.0) << seed;
  }
}

// The scenes of the 1000-scene suites whose walks stopped at a joint's hardware limit (no
// contact) before SSTA chose which foot passes an obstacle first: seed 824 (the right foot
// around a 0.36 m rock in its lane, trailing; the ankle's flexion), 4770 and 4903 (straddled
// boxes, the wider swing leading; the swing hip's adduction). Each now crosses or stops safely,
// on the true geometry.
TEST(Evaluation, TheSuitesFormerHardwareLimitStopsCrossOrStopSafely) {
  const EvalOptions options;
  for (const unsigned seed : {824u, 4770u, 4903u}) {
    const SceneResult r =
        evaluate_scene(evaluation_scene(seed), seed, robot().model, robot().collision, options);
    EXPECT_TRUE(r.outcome == Outcome::kCrossed || r.outcome == Outcome::kStoppedSafely)
        << seed << ": " << to_string(r.outcome) << ", " << r.reason;
    EXPECT_EQ(r.contact_cycles, 0) << seed;
    EXPECT_GT(r.min_clearance_m, 0.01) << seed;
  }
}

TEST(Evaluation, SeededSuiteHasNoCollisionAndStopsBeforeEveryImpassableScene) {
  EvalOptions options;
  options.count = kSuiteScenes;
  options.seed = 1;
  options.jobs = 2;
  int calls = 0, last = -1;
  const EvalSummary s =
      run_evaluation(robot().model, robot().collision, options, [&](int done, int total) {
        ++calls;
        EXPECT_EQ(total, kSuiteScenes);
        EXPECT_GT(done, last);
        last = done;
      });
  EXPECT_EQ(calls, kSuiteScenes + 1);
  ASSERT_EQ(s.scenes, kSuiteScenes);
  EXPECT_EQ(s.collided, 0);
  EXPECT_EQ(s.failed, 0);
  EXPECT_EQ(s.impassable_stopped, s.impassable);
  EXPECT_GE(s.passable_crossed, 0.95 * s.passable);
  for (const SceneResult& r : s.rows) {
    EXPECT_TRUE(std::isfinite(r.min_clearance_m)) << r.seed;
    if (r.outcome == Outcome::kStoppedSafely) {
      EXPECT_FALSE(r.reason.empty()) << r.seed;
      EXPECT_GT(r.failing_obstacle, 0) << r.seed;
    }
  }
  std::printf(
      "suite of %d: %d passable (%d crossed), %d marginal (%d crossed), %d impassable "
      "(%d stopped safely), %d collided\n",
      s.scenes, s.passable, s.passable_crossed, s.marginal, s.marginal_crossed, s.impassable,
      s.impassable_stopped, s.collided);
  if (kSuiteScenes >= 20) {
    EXPECT_GT(s.passable, 0);
    EXPECT_GT(s.impassable, 0);
  }
}

// The suite with perception in the loop (head camera at 320x240, 15 Hz, Kinect noise): the
// same rules hold for what the robot saw as for the true obstacles.
TEST(Evaluation, WithPerceptionInTheLoopNoCollisionAndImpassableScenesStopSafely) {
  EvalOptions options;
  options.count = kSanitized ? 2 : 10;
  options.seed = 1;
  options.jobs = 2;
  options.perception = true;
  const EvalSummary s = run_evaluation(robot().model, robot().collision, options);
  ASSERT_EQ(s.scenes, options.count);
  for (const SceneResult& r : s.rows) {
    std::printf("  seed %u (%s, %s): %s, %d frames, decisions %s, true clearance %.4f m%s%s\n",
                r.seed, r.shapes.c_str(), to_string(r.label), to_string(r.outcome), r.frames,
                r.decisions_match ? "as on the truth" : "DIFFERENT", r.min_clearance_m,
                r.reason.empty() ? "" : ": ", r.reason.c_str());
    EXPECT_GT(r.frames, 0) << r.seed;
    EXPECT_TRUE(std::isfinite(r.min_clearance_m)) << r.seed;
  }
  EXPECT_EQ(s.collided, 0);
  EXPECT_EQ(s.failed, 0);
  EXPECT_EQ(s.impassable_stopped, s.impassable);
  // Safety holds; crossing does not yet: perceived models are deeper than the obstacles (their
  // shadows and dropouts as seen from afar), so SSTA stops before some passable ones
  // (docs/closed-loop.md has the measured rate). Printed, not asserted.
  std::printf("with perception: %d of %d passable scenes crossed, %d scenes with another "
              "decision than on the truth\n",
              s.passable_crossed, s.passable, s.decisions_differ);
  // The summary keeps what perception changed.
  const EvalSummary back = summary_from_json(to_json(s), "perception suite");
  EXPECT_EQ(back.decisions_differ, s.decisions_differ);
}

TEST(Evaluation, ShardsMergeIntoTheWholeSuiteAndTheSummaryIsWritten) {
  EvalOptions options;
  options.count = 4;
  options.seed = 7;
  options.jobs = 1;
  const EvalSummary whole = run_evaluation(robot().model, robot().collision, options);
  std::vector<EvalSummary> parts;
  for (int k = 0; k < 2; ++k) {
    options.shard = k;
    options.shards = 2;
    parts.push_back(summary_from_json(
        to_json(run_evaluation(robot().model, robot().collision, options)), "shard"));
    EXPECT_EQ(parts.back().scenes, 2);
  }
  const EvalSummary merged = merge(parts);
  ASSERT_EQ(merged.rows.size(), whole.rows.size());
  for (std::size_t i = 0; i < whole.rows.size(); ++i) {
    EXPECT_EQ(merged.rows[i].seed, whole.rows[i].seed);
    EXPECT_EQ(merged.rows[i].outcome, whole.rows[i].outcome);
    EXPECT_EQ(merged.rows[i].label, whole.rows[i].label);
  }
  EXPECT_EQ(merged.crossed, whole.crossed);
  EXPECT_EQ(merged.stopped_safely, whole.stopped_safely);

  const std::string dir = (std::filesystem::temp_directory_path() / "hurdle_eval_test").string();
  std::filesystem::remove_all(dir);
  write_summary(whole, dir);
  const cv::Mat png = cv::imread(dir + "/summary.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(png.empty());
  EXPECT_GT(png.cols, 500);
  // A picture, not a blank page: several colours (points, axes, keys).
  cv::Mat grey;
  cv::cvtColor(png, grey, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(grey < 200), 500);
}

TEST(Evaluation, MalformedSummariesAreRejectedByName) {
  EXPECT_THROW(summary_from_json("{", "a.json"), std::invalid_argument);
  EXPECT_THROW(summary_from_json("{\"rows\": 3}", "a.json"), std::invalid_argument);
  try {
    summary_from_json("{\"rows\": [{\"seed\": 1}]}", "a.json");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("a.json: rows[0]"), std::string::npos) << e.what();
  }
  EvalSummary a, b;
  a.rows.push_back({});
  b.rows.push_back({});
  b.rows[0].outcome = Outcome::kCollided;
  EXPECT_THROW(merge({a, b}), std::invalid_argument);
  EvalOptions bad;
  bad.shard = 2;
  bad.shards = 2;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace hurdle::pipeline
