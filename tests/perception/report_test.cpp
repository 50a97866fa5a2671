// The perceive report: PLY files per obstacle and the JSON's required fields.

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "datasets/embree_scene.hpp"
#include "datasets/scene.hpp"
#include "datasets/sensor_model.hpp"
#include "perception/report.hpp"

namespace hurdle::perception {
namespace {

namespace fs = std::filesystem;

// The vertex count a PLY header declares (-1 without one).
long ply_vertices(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line) && line != "end_header") {
    if (line.rfind("element vertex ", 0) == 0) return std::stol(line.substr(15));
  }
  return -1;
}

TEST(Report, PlyFilesHoldTheCloudTheUnseenPointsAndTheSsvs) {
  // The tall prism whose slopes the Kinect model drops: it has unseen points.
  const std::string json =
      R"({"obstacles": [{"id": 1, "shape": "prism", "size": [0.484, 0.296, 0.536],
      "position": [2.05, 0.05, 0], "yaw": 0.0}]})";
  const datasets::EmbreeScene es(datasets::parse_scene(json, "prism", "."));
  datasets::Frame f;
  f.X_WC = datasets::CameraPath{}.pose_at(0.0);
  std::vector<float> incidence;
  f.depth = es.render(f.intrinsics, *f.X_WC, nullptr, &incidence);
  std::mt19937 rng(7);
  datasets::SensorModel::kinect().apply(f.depth, incidence, f.intrinsics, rng);
  DetectorOptions o;
  o.keep_clouds = true;
  ObstacleDetector det(o);
  const FrameObstacles r = det.detect(f);
  ASSERT_EQ(r.obstacles.size(), 1u);
  const fs::path dir = fs::path(testing::TempDir()) / "hurdle_report_ply";
  fs::remove_all(dir);
  EXPECT_EQ(write_ply_files(dir, 3, r), 3);
  EXPECT_EQ(ply_vertices(dir / "frame_3_obstacle_1_points.ply"),
            static_cast<long>(r.obstacles[0].cloud.size()));
  EXPECT_EQ(ply_vertices(dir / "frame_3_obstacle_1_unseen.ply"),
            static_cast<long>(r.obstacles[0].unseen.size()));
  EXPECT_GT(r.obstacles[0].unseen.size(), 0u);
  const auto ssv = datasets::read_mesh(dir / "frame_3_obstacle_1_ssv.ply");  // a closed mesh
  EXPECT_GT(ssv.triangles.size(), 0u);
  // The JSON names what the issue asks for.
  const std::string out = to_json({r});
  for (const char* key : {"\"frames\"", "\"timestamp\"", "\"obstacles\"", "\"ssvs\"", "\"box\"",
                          "\"floor\"", "\"radius\"", "\"vertices\""}) {
    EXPECT_NE(out.find(key), std::string::npos) << key;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace hurdle::perception
