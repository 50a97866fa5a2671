// The perceive report: PLY files per obstacle, the JSON parsed against the frame it reports, and
// the overlay picture against Embree's pixel labels.

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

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
  // The JSON, parsed: its structure and the values of the frame it reports.
  const nlohmann::json j = nlohmann::json::parse(to_json({r}));
  EXPECT_EQ(j.at("frame"), "world");
  ASSERT_EQ(j.at("frames").size(), 1u);
  const auto& jf = j.at("frames").at(0);
  EXPECT_DOUBLE_EQ(jf.at("timestamp").get<double>(), r.timestamp);
  {  // the camera's pose: maps the camera's origin and axes as the detector's X_WC does
    const auto& t = jf.at("X_WC").at("translation");
    const auto& q = jf.at("X_WC").at("quaternion_xyzw");
    const Eigen::Quaterniond Q(q.at(3).get<double>(), q.at(0).get<double>(), q.at(1).get<double>(),
                               q.at(2).get<double>());
    const Eigen::Vector3d T(t.at(0).get<double>(), t.at(1).get<double>(), t.at(2).get<double>());
    EXPECT_NEAR(Q.norm(), 1.0, 1e-12);
    const Eigen::Vector3d p_C(0.3, -0.2, 1.5);
    EXPECT_LT((Q * p_C + T - r.X_WC * p_C).norm(), 1e-9);
  }
  ASSERT_EQ(jf.at("obstacles").size(), r.obstacles.size());
  const auto& jo = jf.at("obstacles").at(0);
  const DetectedObstacle& ob = r.obstacles[0];
  EXPECT_EQ(jo.at("points").get<int>(), ob.points);
  EXPECT_EQ(jo.at("kind").get<std::string>(), ob.kind);
  ASSERT_EQ(jo.at("ssvs").size(), ob.ssvs.size());
  for (std::size_t k = 0; k < ob.ssvs.size(); ++k) {
    const auto& js = jo.at("ssvs").at(k);
    const geometry::Ssv& s = ob.ssvs[k];
    EXPECT_EQ(js.at("type").get<std::string>(), geometry::to_string(s.type()));
    EXPECT_DOUBLE_EQ(js.at("radius").get<double>(), s.radius());
    ASSERT_EQ(js.at("vertices").size(), static_cast<std::size_t>(s.vertex_count()));
    for (int v = 0; v < s.vertex_count(); ++v) {
      const auto& jv = js.at("vertices").at(static_cast<std::size_t>(v));
      ASSERT_EQ(jv.size(), 3u);
      for (int c = 0; c < 3; ++c)
        EXPECT_DOUBLE_EQ(jv.at(static_cast<std::size_t>(c)).get<double>(), s.vertex(v)[c]);
    }
  }
  const auto& jb = jo.at("box");
  for (int c = 0; c < 3; ++c) {
    EXPECT_DOUBLE_EQ(jb.at("center").at(static_cast<std::size_t>(c)).get<double>(),
                     ob.box.center[c]);
    EXPECT_DOUBLE_EQ(jb.at("size").at(static_cast<std::size_t>(c)).get<double>(), ob.box.size[c]);
    EXPECT_DOUBLE_EQ(j.at("floor").at("normal").at(static_cast<std::size_t>(c)).get<double>(),
                     r.floor.normal[c]);
  }
  EXPECT_DOUBLE_EQ(jb.at("yaw").get<double>(), ob.box.yaw);
  EXPECT_DOUBLE_EQ(j.at("floor").at("offset").get<double>(), r.floor.offset);
  EXPECT_EQ(j.at("environment").size(), r.obstacles.size());
  // Without a pose the results are in the floor frame the detector made; the JSON says where
  // the camera is in it: the head camera 1.75 m above the floor.
  datasets::Frame no_pose = f;
  no_pose.X_WC.reset();
  const nlohmann::json jn = nlohmann::json::parse(to_json({det.detect(no_pose)}));
  EXPECT_EQ(jn.at("frame"), "floor");
  EXPECT_NEAR(jn.at("frames").at(0).at("X_WC").at("translation").at(2).get<double>(), 1.75, 0.01);
  fs::remove_all(dir);
}

// The overlay colours what the detector found where Embree says the obstacle is, and leaves the
// far floor grey.
TEST(Report, OverlayPngColoursTheObstacleWhereEmbreeSeesIt) {
  const datasets::EmbreeScene es(datasets::builtin_scene("exp1"));
  datasets::Frame f;
  f.X_WC = datasets::CameraPath{Eigen::Vector3d(-0.6, 0.0, 1.75)}.pose_at(0.0);
  std::vector<int> labels;
  f.depth = es.render(f.intrinsics, *f.X_WC, &labels);
  DetectorOptions o;
  o.keep_clouds = true;
  ObstacleDetector det(o);
  const FrameObstacles r = det.detect(f);
  ASSERT_EQ(r.obstacles.size(), 1u);
  const fs::path file = fs::path(testing::TempDir()) / "hurdle_overlay.png";
  write_overlay_png(file, f, r);
  const cv::Mat img = cv::imread(file.string(), cv::IMREAD_COLOR);
  ASSERT_EQ(img.cols, f.intrinsics.width);
  ASSERT_EQ(img.rows, f.intrinsics.height);
  int obstacle = 0, coloured = 0, far_floor = 0, far_grey = 0;
  for (int v = 0; v < img.rows; ++v) {
    for (int u = 0; u < img.cols; ++u) {
      const cv::Vec3b px = img.at<cv::Vec3b>(v, u);
      const bool grey = px[0] == px[1] && px[1] == px[2];
      const int label = labels[static_cast<std::size_t>(v) * img.cols + u];
      if (label > 0) {
        ++obstacle;
        coloured += !grey;
      } else if (label == datasets::EmbreeScene::kFloor && v < img.rows / 4) {
        ++far_floor;
        far_grey += grey;
      }
    }
  }
  ASSERT_GT(obstacle, 1000);
  EXPECT_GT(coloured, 0.95 * obstacle);
  ASSERT_GT(far_floor, 1000);
  EXPECT_EQ(far_grey, far_floor);
  fs::remove(file);
  // Bad input: a depth image of another size than the intrinsics, an unwritable path.
  datasets::Frame small = f;
  small.depth.width = 320;
  try {
    write_overlay_png(file, small, r);
    ADD_FAILURE() << "a 320-wide depth image with 640x480 intrinsics was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(
        std::string(e.what()).find(
            "write_overlay_png: expected a 640x480 depth image (the intrinsics), got 320x480"),
        std::string::npos)
        << e.what();
  }
  EXPECT_THROW(write_overlay_png(fs::path("/nonexistent-dir/x.png"), f, r), std::runtime_error);
}

}  // namespace
}  // namespace hurdle::perception
