// Frames built to be hard (datasets::adversarial_frame): each gives a result (or a clear error),
// finite SSVs, and a cluster too large to fit point by point is fitted on cells, says so, and
// still holds every sampled point.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "datasets/synth.hpp"
#include "geometry/distance.hpp"
#include "perception/obstacle_detector.hpp"

namespace hurdle::perception {
namespace {

using datasets::Adversarial;

TEST(AdversarialFrames, EachGivesAResultWithFiniteSsvs) {
  DetectorOptions refined;
  refined.refine_floor = true;
  for (const bool refine : {false, true}) {
    ObstacleDetector detector(refine ? refined : DetectorOptions{});
    for (const Adversarial kind : datasets::all_adversarial()) {
      SCOPED_TRACE(std::string(datasets::to_string(kind)) + (refine ? ", floor refined" : ""));
      const datasets::Frame frame = datasets::adversarial_frame(kind);
      FrameObstacles r;
      ASSERT_NO_THROW(r = detector.detect(frame));
      for (const DetectedObstacle& ob : r.obstacles) {
        ASSERT_FALSE(ob.ssvs.empty());
        for (const geometry::Ssv& s : ob.ssvs) {
          EXPECT_TRUE(std::isfinite(s.radius()));
          for (int i = 0; i < s.vertex_count(); ++i) EXPECT_TRUE(s.vertex(i).allFinite());
        }
        EXPECT_TRUE(std::isfinite(ob.box.top()));
      }
      if (kind == Adversarial::kEmpty) {
        EXPECT_TRUE(r.obstacles.empty());
        EXPECT_EQ(r.note, "no valid depth in the frame");
      }
      if (r.floor.found) {
        EXPECT_TRUE(r.floor.normal.allFinite());
        EXPECT_NEAR(r.floor.normal.norm(), 1.0, 1e-9);
        EXPECT_TRUE(std::isfinite(r.floor.offset));
      }
    }
  }
}

// A wall 0.4 m in front of the camera and a surface of every pixel: one cluster each, fitted on
// cells (the note says so), every sampled pixel's point above the floor cut inside the SSVs.
TEST(AdversarialFrames, OneHugeClusterIsFittedOnCellsAndHoldsEveryPoint) {
  DetectorOptions options;
  ObstacleDetector detector(options);
  for (const Adversarial kind : {Adversarial::kWall, Adversarial::kOneCluster}) {
    SCOPED_TRACE(datasets::to_string(kind));
    const datasets::Frame frame = datasets::adversarial_frame(kind);
    const FrameObstacles r = detector.detect(frame);
    ASSERT_EQ(r.obstacles.size(), 1u);
    EXPECT_NE(r.note.find("max_fit_points"), std::string::npos) << r.note;
    const DetectedObstacle& ob = r.obstacles.front();
    EXPECT_GT(ob.points, options.max_fit_points);
    int checked = 0;
    for (int v = 0; v < frame.depth.height; v += options.stride) {
      for (int u = 0; u < frame.depth.width; u += options.stride) {
        const double z = frame.depth.at(u, v);
        if (!(z > 0.0) || z > options.max_range) continue;
        const Eigen::Vector3d p_W =
            *frame.X_WC * datasets::back_project(frame.intrinsics, u, v, z);
        // At or below the floor cut (the floor z = 0 of the pose, none being found) a pixel is
        // floor, not the cluster's.
        if (r.floor.height(p_W) <= options.min_height + 1e-6) continue;
        double d = 1e9;
        for (const geometry::Ssv& s : ob.ssvs) {
          d = std::min(d, geometry::distance(geometry::Ssv::point(p_W, 0.0), s).distance);
        }
        ASSERT_LE(d, 0.0) << "pixel (" << u << ", " << v << ")";
        ++checked;
      }
    }
    EXPECT_GT(checked, options.max_fit_points);
  }
}

}  // namespace
}  // namespace hurdle::perception
