// The pipeline layer's scene -> obstacle SSV models (enclosing the true shapes), the paper's
// figures as pictures a person can look at, and seeded random scenes walked end to end with SSTA
// and RCA: no contact (SSV distances of the collision model) or a safe stop before an obstacle.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "geometry/distance.hpp"
#include "pipeline/figures.hpp"
#include "pipeline/obstacle_models.hpp"
#include "walking/walk.hpp"
#include "tests/walking/walk_util.hpp"

namespace hurdle::pipeline {
namespace {

// Signed distance of p to the union of the SSVs (negative inside).
double union_distance(const std::vector<geometry::Ssv>& ssvs, const Eigen::Vector3d& p) {
  double d = 1e9;
  const geometry::Ssv point = geometry::Ssv::point(p, 0.0);
  for (const geometry::Ssv& s : ssvs) d = std::min(d, geometry::distance(point, s).distance);
  return d;
}

TEST(ObstacleModels, EncloseTheTrueShapesOfRandomScenes) {
  int checked = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const datasets::Scene scene = datasets::builtin_scene("random:" + std::to_string(seed));
    for (const datasets::SceneObstacle& o : scene.obstacles) {
      const walking::Obstacle m = obstacle_model(o, 0.0, ObstacleModelKind::kEnclosing);
      ASSERT_FALSE(m.ssvs_W.empty());
      for (const Eigen::Vector3d& v : o.mesh_W(0.0).vertices) {
        ASSERT_LE(union_distance(m.ssvs_W, v), 1e-9)
            << "seed " << seed << ", obstacle " << o.id << " (" << to_string(o.shape.kind) << ")";
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST(ObstacleModels, Exp1IsThePapersLineSsvAndEnclosesTheBox) {
  const datasets::Scene scene = datasets::builtin_scene("exp1");
  const walking::Obstacle m = obstacle_model(scene.obstacles.at(0), 0.0, ObstacleModelKind::kPaper);
  ASSERT_EQ(m.ssvs_W.size(), 1u);
  EXPECT_EQ(m.ssvs_W[0].type(), geometry::SsvType::kLine);
  EXPECT_DOUBLE_EQ(m.ssvs_W[0].radius(), 0.10);
  EXPECT_NEAR(m.ssvs_W[0].vertex(0).z(), 0.07, 1e-12);
  for (const Eigen::Vector3d& v : scene.obstacles[0].mesh_W(0.0).vertices) {
    EXPECT_LE(union_distance(m.ssvs_W, v), 1e-9);
  }
}

using walking::test::lola;
using walking::test::lola_collision;

walking::WalkLog walk_scene(const std::string& name) {
  const datasets::Scene scene = datasets::builtin_scene(name);
  std::vector<walking::Obstacle> obstacles = obstacle_models(scene);
  double far = 0.0;
  for (const walking::Obstacle& o : obstacles) {
    far = std::max(far, geometry::axis_aligned_box(o.ssvs_W).max.x());
  }
  walking::WalkOptions options;
  options.controller = walking::rca_controller_options();
  return walking::run_obstacle_walk(lola(), lola_collision(), far + 1.0, 0.3,
                                    std::move(obstacles), options);
}

TEST(Figures, Fig3AndFig4ArePicturesOfTheWalk) {
  const walking::WalkLog log = walk_scene("exp1");
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "hurdle_figures_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  write_walk_figures(log, dir.string());
  for (const char* name : {"fig3.png", "fig4.png"}) {
    const cv::Mat img = cv::imread((dir / name).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << name;
    EXPECT_GE(img.cols, 1000);
    // Mostly white background, with black and green curves.
    int white = 0, green = 0, black = 0, red = 0;
    for (int r = 0; r < img.rows; ++r) {
      for (int c = 0; c < img.cols; ++c) {
        const cv::Vec3b p = img.at<cv::Vec3b>(r, c);  // BGR
        white += p[0] > 240 && p[1] > 240 && p[2] > 240;
        green += p[1] > 120 && p[0] < 60 && p[2] < 60;
        black += p[0] < 40 && p[1] < 40 && p[2] < 40;
        red += p[2] > 180 && p[1] < 60 && p[0] < 60;
      }
    }
    const int n = img.rows * img.cols;
    EXPECT_GT(white, n / 2) << name;
    EXPECT_GT(green, 500) << name;
    EXPECT_GT(black, 500) << name;
    if (std::string(name) == "fig3.png") {
      EXPECT_GT(red, 200) << "the obstacle's box";
    }
  }
  walking::WalkLog empty;
  EXPECT_THROW(write_walk_figures(empty, dir.string()), std::invalid_argument);
}

// Seeded random scenes (boxes, prisms, cylinders, spheres, some impassable): every walk ends
// without an SSV contact, crossing what SSTA judged passable and stopping in front of the rest,
// with finite values throughout.
TEST(RandomScenes, WalkedWithoutContactOrStoppedSafely) {
  int crossed = 0, stopped = 0;
  for (unsigned seed : {1u, 2u, 3u, 6u, 8u}) {
    const walking::WalkLog log = walk_scene("random:" + std::to_string(seed));
    const walking::WalkReport& r = log.report;
    EXPECT_TRUE(r.completed) << "seed " << seed << ": " << r.stop_reason;
    EXPECT_EQ(r.contact_cycles, 0) << "seed " << seed << ": " << r.min_clearance_m << " m, "
                                   << r.closest_link << " at " << r.closest_t << " s";
    for (const walking::RobotState& s : log.states) ASSERT_TRUE(s.q.allFinite()) << seed;
    (r.reached_goal ? crossed : stopped) += 1;
  }
  EXPECT_GE(crossed, 1);  // seed 8: one obstacle, stepped over
  EXPECT_GE(stopped, 1);
  RecordProperty("crossed", crossed);
  RecordProperty("stopped", stopped);
  std::printf("random scenes: %d crossed, %d stopped safely before an obstacle\n", crossed,
              stopped);
}

}  // namespace
}  // namespace hurdle::pipeline
