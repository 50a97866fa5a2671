// The detector on synthetic frames against Embree ground truth, on the real fixtures, and on
// bad input.

#include <filesystem>

#include <gtest/gtest.h>

#include "datasets/embree_scene.hpp"
#include "datasets/io.hpp"
#include "datasets/scene.hpp"
#include "datasets/sensor_model.hpp"
#include "geometry/distance.hpp"
#include "perception/obstacle_detector.hpp"
#include "tests/real_fixtures.hpp"

namespace hurdle::perception {
namespace {

using Eigen::Vector3d;
namespace fs = std::filesystem;

datasets::Frame render(const datasets::EmbreeScene& es, const Eigen::Isometry3d& X_WC, bool noise,
                       unsigned seed = 1) {
  datasets::Frame f;
  f.X_WC = X_WC;
  std::vector<float> incidence;
  f.depth = es.render(f.intrinsics, X_WC, nullptr, &incidence);
  if (noise) {
    std::mt19937 rng(seed);
    datasets::SensorModel::kinect().apply(f.depth, incidence, f.intrinsics, rng);
  }
  return f;
}

// Fraction of the true obstacle's visible surface samples inside any detected obstacle's SSVs.
double enclosed_fraction(const datasets::EmbreeScene& es, int id, const datasets::Frame& f,
                         const FrameObstacles& r,
                         const Eigen::Isometry3d& X_WW = Eigen::Isometry3d::Identity()) {
  const auto visible = es.visible(es.surface_samples(id, 20000, 3), f.intrinsics, *f.X_WC);
  if (visible.empty()) return -1;
  int inside = 0;
  for (const auto& p : visible) {
    const Vector3d q = X_WW * p;
    bool in = false;
    for (const auto& ob : r.obstacles) {
      for (const auto& s : ob.ssvs)
        in = in || geometry::distance(geometry::Ssv::point(q, 0), s).distance <= 1e-9;
    }
    inside += in;
  }
  return static_cast<double>(inside) / static_cast<double>(visible.size());
}

const datasets::CameraPath kPath{Vector3d(-0.6, 0.0, 1.75)};

TEST(ObstacleDetector, Exp1NoiseFreeOneObstacleEnclosedOnTheFloor) {
  const datasets::Scene scene = datasets::builtin_scene("exp1");
  const datasets::EmbreeScene es(scene);
  const datasets::Frame f = render(es, kPath.pose_at(0.0), false);
  ObstacleDetector det;
  const FrameObstacles r = det.detect(f);
  ASSERT_TRUE(r.floor.found);
  EXPECT_LE((r.floor.normal - Vector3d::UnitZ()).norm(), 1e-3);
  EXPECT_NEAR(r.floor.offset, 0.0, 2e-3);
  ASSERT_EQ(r.obstacles.size(), 1u) << r.note;
  const auto& ob = r.obstacles[0];
  EXPECT_EQ(enclosed_fraction(es, 1, f, r), 1.0);
  EXPECT_NEAR(ob.box.top(), 0.161, 2e-3);   // the box of the points: the true height
  EXPECT_NEAR(ob.box.bottom(), 0.0, 2e-3);  // reaches the (fitted) floor
  EXPECT_NEAR(ob.box.center.x(), 1.2, 0.08);
  EXPECT_NEAR(ob.box.center.y(), scene.obstacles[0].X_WO.translation().y(), 0.03);
}

TEST(ObstacleDetector, CourseAndExp2NoiseFree) {
  for (const char* name : {"exp2", "course"}) {
    const datasets::EmbreeScene es(datasets::builtin_scene(name));
    const datasets::Frame f = render(es, kPath.pose_at(0.0), false);
    ObstacleDetector det;
    const FrameObstacles r = det.detect(f);
    const std::size_t expected = std::string(name) == "course" ? 2 : 1;
    ASSERT_EQ(r.obstacles.size(), expected) << name;
    for (int id = 1; id <= static_cast<int>(expected); ++id)
      EXPECT_EQ(enclosed_fraction(es, id, f, r), 1.0) << name << " " << id;
  }
}

TEST(ObstacleDetector, KinectNoiseStillEncloses999PerMille) {
  const datasets::EmbreeScene es(datasets::builtin_scene("course"));
  ObstacleDetector det;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const datasets::Frame f = render(es, kPath.pose_at(0.3 * seed), true, seed);
    const FrameObstacles r = det.detect(f);
    ASSERT_GE(r.obstacles.size(), 2u) << "seed " << seed;
    for (int id = 1; id <= 2; ++id) {
      EXPECT_GE(enclosed_fraction(es, id, f, r), 0.999)
          << "seed " << seed << " id " << id << " of " << r.obstacles.size();
    }
  }
}

// A low prism with faces sloping 14 degrees: the floor cut (2 cm) removes an 8 cm strip at the
// foot of each slope, which the walk down the strip restores. Before it, this prism (case 79 of
// the accuracy study) had 95.8 % of its visible surface inside and a 0.316 m wide box.
TEST(ObstacleDetector, LowSlopedPrismEnclosedDownToItsFoot) {
  const std::string json =
      R"({"obstacles": [{"id": 1, "shape": "prism", "size": [0.118, 0.469, 0.062],
      "position": [1.98, -0.31, 0], "yaw": 0.791}]})";
  const datasets::EmbreeScene es(datasets::parse_scene(json, "low prism", "."));
  const datasets::CameraPath head;  // as in the accuracy study
  const datasets::Frame f = render(es, head.pose_at(0.0), false);
  ObstacleDetector det;
  const FrameObstacles r = det.detect(f);
  ASSERT_EQ(r.obstacles.size(), 1u);
  EXPECT_EQ(enclosed_fraction(es, 1, f, r), 1.0);
  // The box's footprint reaches the foot of the slopes: the prism is 0.469 m wide.
  EXPECT_GT(std::max(r.obstacles[0].box.size.x(), r.obstacles[0].box.size.y()), 0.46);
}

// A tall prism running away from the camera: its slopes are seen at about 81 degrees, beyond the
// Kinect model's 75, so the sensor returns only the near end face. The dropout fill keeps the
// slopes inside the SSVs; the box measures what was seen, and so is the same without the fill.
TEST(ObstacleDetector, DropoutsOfFacesSeenEdgeOnAreFilledIntoTheSsvsNotTheBox) {
  const std::string json =
      R"({"obstacles": [{"id": 1, "shape": "prism", "size": [0.484, 0.296, 0.536],
      "position": [2.05, 0.05, 0], "yaw": 0.0}]})";
  const datasets::EmbreeScene es(datasets::parse_scene(json, "prism", "."));
  const datasets::CameraPath head;  // as in the accuracy study
  const datasets::Frame f = render(es, head.pose_at(0.0), true, 7);
  DetectorOptions keep;
  keep.keep_clouds = true;
  DetectorOptions no_fill = keep;
  no_fill.dropout_reach = 0;
  ObstacleDetector det(keep), plain(no_fill);
  const FrameObstacles r = det.detect(f), r0 = plain.detect(f);
  ASSERT_EQ(r.obstacles.size(), 1u);
  ASSERT_EQ(r0.obstacles.size(), 1u);
  EXPECT_TRUE(r0.obstacles[0].unseen.empty());
  EXPECT_FALSE(r.obstacles[0].unseen.empty());
  const double with_fill = enclosed_fraction(es, 1, f, r),
               without = enclosed_fraction(es, 1, f, r0);
  EXPECT_GE(with_fill, 0.999);
  EXPECT_LT(without, 0.9);
  double lowest = 1.0;  // above the detected floor: the fill ends where each ray meets it
  for (const auto& p : r.obstacles[0].unseen) lowest = std::min(lowest, r.floor.height(p));
  EXPECT_GE(lowest, -1e-9);
  EXPECT_TRUE(r.obstacles[0].box.center.isApprox(r0.obstacles[0].box.center, 1e-12));
  EXPECT_TRUE(r.obstacles[0].box.size.isApprox(r0.obstacles[0].box.size, 1e-12));
}

// Missing depth just above exp1's box, enclosed by the floor around it, is filled; the same
// missing depth running up to the image border (as the room beyond the sensor's range does) is
// not.
TEST(ObstacleDetector, OnlyDropoutsTheImageEnclosesAreFilled) {
  const datasets::EmbreeScene es(datasets::builtin_scene("exp1"));
  datasets::Frame f;
  f.X_WC = kPath.pose_at(0.0);
  std::vector<int> labels;
  f.depth = es.render(f.intrinsics, *f.X_WC, &labels);
  int top = f.depth.height, left = f.depth.width, right = -1;
  for (int v = 0; v < f.depth.height; ++v) {
    for (int u = 0; u < f.depth.width; ++u) {
      if (labels[static_cast<std::size_t>(v) * f.depth.width + u] <= 0) continue;
      top = std::min(top, v);
      left = std::min(left, u);
      right = std::max(right, u);
    }
  }
  ASSERT_GT(top, 20);
  ASSERT_GT(right, left);
  auto with_hole = [&](int from_row) {
    datasets::Frame g = f;
    for (int v = from_row; v < top; ++v) {
      for (int u = left; u <= right; ++u)
        g.depth.depth_m[static_cast<std::size_t>(v) * g.depth.width + u] = 0.0f;
    }
    return g;
  };
  DetectorOptions keep;
  keep.keep_clouds = true;
  ObstacleDetector det(keep);
  const FrameObstacles enclosed = det.detect(with_hole(top - 12));
  const FrameObstacles open = det.detect(with_hole(0));
  ASSERT_EQ(enclosed.obstacles.size(), 1u);
  ASSERT_EQ(open.obstacles.size(), 1u);
  EXPECT_FALSE(enclosed.obstacles[0].unseen.empty());
  EXPECT_TRUE(open.obstacles[0].unseen.empty());
}

// A structured-light sensor's projector shadow, rendered: a box half a metre high seen by the head
// camera, and every pixel whose surface point the projector (7.5 cm along the camera's +x) does not
// see set to no depth. The shadow test leaves that shadow unfilled; a projector assumed on the
// wrong side (or none) fills it. What the camera sees of the box stays inside.
TEST(ObstacleDetector, ProjectorShadowIsNotFilled) {
  const std::string json =
      R"({"obstacles": [{"id": 1, "shape": "box", "size": [0.1, 0.3, 0.5],
      "position": [1.3, 0.0, 0], "yaw": 0.2}]})";
  const datasets::EmbreeScene es(datasets::parse_scene(json, "tall box", "."));
  datasets::Frame f = render(es, kPath.pose_at(0.0), false);
  const datasets::Intrinsics& K = f.intrinsics;
  const Vector3d baseline(0.075, 0.0, 0.0);
  Eigen::Isometry3d X_CP = Eigen::Isometry3d::Identity();
  X_CP.translation() = baseline;
  const datasets::DepthImage projector = es.render(K, *f.X_WC * X_CP);
  const datasets::DepthImage seen = f.depth;
  int shadowed = 0;
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const float z = seen.at(u, v);
      if (!(z > 0.0f)) continue;
      const Vector3d p_P = datasets::back_project(K, u, v, z) - baseline;
      const double up = K.fx * p_P.x() / p_P.z() + K.cx, vp = K.fy * p_P.y() / p_P.z() + K.cy;
      const int u0 = static_cast<int>(std::floor(up)), v0 = static_cast<int>(std::floor(vp));
      if (u0 < 0 || v0 < 0 || u0 + 1 >= K.width || v0 + 1 >= K.height) continue;
      // Hidden if all four projector pixels around it see something at least 1 cm nearer.
      bool hidden = true;
      for (int dv = 0; dv <= 1; ++dv) {
        for (int du = 0; du <= 1; ++du) {
          const float zp = projector.at(u0 + du, v0 + dv);
          hidden = hidden && zp > 0.0f && zp < p_P.z() - 0.01;
        }
      }
      if (!hidden) continue;
      f.depth.depth_m[static_cast<std::size_t>(v) * K.width + u] = 0.0f;
      ++shadowed;
    }
  }
  ASSERT_GT(shadowed, 150);
  DetectorOptions right;
  right.keep_clouds = true;
  ASSERT_EQ(right.shadow_baselines, std::vector<double>{0.075});  // the default: a Kinect's
  DetectorOptions none = right, wrong = right;
  none.shadow_baselines.clear();
  wrong.shadow_baselines = {-0.075};
  ObstacleDetector d_right(right), d_none(none), d_wrong(wrong);
  const FrameObstacles r = d_right.detect(f), r0 = d_none.detect(f), rw = d_wrong.detect(f);
  ASSERT_EQ(r.obstacles.size(), 1u);
  ASSERT_EQ(r0.obstacles.size(), 1u);
  ASSERT_EQ(rw.obstacles.size(), 1u);
  std::printf("  %d shadowed pixels; unseen points: projector at +x %zu, none %zu, at -x %zu\n",
              shadowed, r.obstacles[0].unseen.size(), r0.obstacles[0].unseen.size(),
              rw.obstacles[0].unseen.size());
  ASSERT_GT(r0.obstacles[0].unseen.size(), 100u);
  EXPECT_LT(r.obstacles[0].unseen.size(), r0.obstacles[0].unseen.size() / 5);
  EXPECT_GT(rw.obstacles[0].unseen.size(), r0.obstacles[0].unseen.size() / 2);
  EXPECT_LT(r.obstacles[0].volume, r0.obstacles[0].volume);
  EXPECT_GE(enclosed_fraction(es, 1, f, r), 0.999);
}

// The Kinect model's mixed pixels float behind exp1's box (8 cm deep) and make it look twice as
// deep; dropping them brings the measured depth nearer the truth, keeps every point of the
// cluster inside and the visible surface enclosed.
TEST(ObstacleDetector, MixedPixelsAreDropped) {
  const datasets::EmbreeScene es(datasets::builtin_scene("exp1"));
  DetectorOptions keep;
  keep.keep_clouds = true;
  DetectorOptions off = keep;
  off.mixed_pixel_jump = 0.0;
  ObstacleDetector det(keep), plain(off);
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const datasets::Frame f = render(es, kPath.pose_at(0.1 * seed), true, seed);
    const FrameObstacles r = det.detect(f), r0 = plain.detect(f);
    ASSERT_EQ(r.obstacles.size(), 1u);
    ASSERT_EQ(r0.obstacles.size(), 1u);
    const double depth = r.obstacles[0].box.size.x(), depth0 = r0.obstacles[0].box.size.x();
    std::printf("  seed %u: exp1 box depth %.3f m with mixed pixels dropped, %.3f m kept\n", seed,
                depth, depth0);
    EXPECT_LT(depth, depth0 - 0.02) << seed;
    EXPECT_LT(depth, 0.14) << seed;  // the true depth is 0.08 m
    EXPECT_LT(r.obstacles[0].points, r0.obstacles[0].points);
    EXPECT_GE(enclosed_fraction(es, 1, f, r), 0.999) << seed;
  }
}

// A thin prism whose end face the camera sees at about 88 degrees: a fraction of a pixel wide,
// so no pixel measures how far back it reaches (case 1 of the accuracy study). The side-contour
// shadows enclose it; by default (off) part of it stays outside.
TEST(ObstacleDetector, SideContourShadowsEncloseAFaceSeenEdgeOn) {
  const std::string json =
      R"({"obstacles": [{"id": 1, "shape": "prism", "size": [0.087, 0.195, 0.446],
      "position": [2.21, 0.11, 0], "yaw": 1.5708}]})";
  const datasets::EmbreeScene es(datasets::parse_scene(json, "thin prism", "."));
  const datasets::CameraPath head;
  const datasets::Frame f = render(es, head.pose_at(0.0), false);
  DetectorOptions shadows;
  shadows.shadow_side_contours = true;
  ObstacleDetector det(shadows), plain;
  const FrameObstacles r = det.detect(f), r0 = plain.detect(f);
  ASSERT_EQ(r.obstacles.size(), 1u);
  ASSERT_EQ(r0.obstacles.size(), 1u);
  EXPECT_EQ(enclosed_fraction(es, 1, f, r), 1.0);
  EXPECT_LT(enclosed_fraction(es, 1, f, r0), 0.99);
}

// Two boxes forming an L on the floor are one cluster: it gets a set of SSVs tighter than the
// best single SSV, and every visible sample of both boxes stays inside.
TEST(ObstacleDetector, LShapedObstacleGetsATighterSetThatStillEncloses) {
  const std::string json =
      R"({"obstacles": [
      {"id": 1, "shape": "box", "size": [0.1, 0.6, 0.25], "position": [1.6, 0, 0], "yaw": -0.5},
      {"id": 2, "shape": "box", "size": [0.5, 0.1, 0.25], "position": [1.9834, 0.0756, 0],
       "yaw": -0.5}]})";  // an L, turned so that no face is seen edge-on
  const datasets::EmbreeScene es(datasets::parse_scene(json, "ell", "."));
  const datasets::Frame f = render(es, kPath.pose_at(0.0), false);
  ObstacleDetector det;
  DetectorOptions single_opt;
  single_opt.max_ssvs = 1;
  ObstacleDetector single(single_opt);
  const FrameObstacles r = det.detect(f), r1 = single.detect(f);
  ASSERT_EQ(r.obstacles.size(), 1u);
  ASSERT_EQ(r1.obstacles.size(), 1u);
  EXPECT_GE(r.obstacles[0].ssvs.size(), 2u) << r.obstacles[0].kind;
  EXPECT_LT(r.obstacles[0].volume, 0.8 * r1.obstacles[0].volume);
  for (int id = 1; id <= 2; ++id) EXPECT_EQ(enclosed_fraction(es, id, f, r), 1.0) << id;
}

TEST(ObstacleDetector, WithoutAPoseTheFloorDefinesTheFrame) {
  const datasets::EmbreeScene es(datasets::builtin_scene("exp1"));
  datasets::Frame f = render(es, kPath.pose_at(0.0), false);
  f.X_WC.reset();
  ObstacleDetector det;
  const FrameObstacles r = det.detect(f);
  ASSERT_TRUE(r.floor.found);
  ASSERT_EQ(r.obstacles.size(), 1u);
  EXPECT_NEAR(r.obstacles[0].box.top(), 0.161, 5e-3);
  EXPECT_NEAR(r.X_WC.translation().z(), 1.75, 5e-3);  // camera height recovered
}

// The floor under Kinect noise against the true plane z = 0, with the pose known (the camera
// 1.75 m up) and without it (the floor then defines W: the camera's height above it and the
// tilt of its optical axis against the true one), over seeded renders along the head-camera
// path; RANSAC's own refinement (the default) and the refinement to its fixed point
// (DetectorOptions::refine_floor).
TEST(ObstacleDetector, FloorUnderKinectNoiseAgainstTheTruePlane) {
  for (const bool refine : {false, true}) {
    DetectorOptions o;
    o.refine_floor = refine;
    ObstacleDetector det(o);
    for (const char* name : {"exp1", "course"}) {
      const datasets::EmbreeScene es(datasets::builtin_scene(name));
      double offset = 0.0, tilt = 0.0, height = 0.0, axis = 0.0;  // the worst
      for (unsigned seed = 1; seed <= 12; ++seed) {
        const Eigen::Isometry3d X_WC = kPath.pose_at(0.1 * (seed - 1));
        datasets::Frame f = render(es, X_WC, true, seed);
        const FrameObstacles r = det.detect(f);
        ASSERT_TRUE(r.floor.found) << name << " seed " << seed;
        offset = std::max(offset, std::abs(r.floor.offset));
        tilt = std::max(tilt, std::acos(std::min(1.0, r.floor.normal.z())));
        f.X_WC.reset();
        const FrameObstacles u = det.detect(f);
        ASSERT_TRUE(u.floor.found) << name << " seed " << seed;
        height = std::max(height, std::abs(u.X_WC.translation().z() - X_WC.translation().z()));
        const double true_down = std::asin(-X_WC.linear().col(2).z());
        const double seen_down = std::asin(-u.X_WC.linear().col(2).z());
        axis = std::max(axis, std::abs(seen_down - true_down));
      }
      std::printf(
          "%s, %s, 12 Kinect frames, worst: pose known: offset %.4f m, tilt %.3f deg; "
          "no pose: camera height %.4f m off, axis %.3f deg off\n",
          refine ? "refined to its fixed point" : "RANSAC's refinement", name, offset,
          tilt * 180.0 / M_PI, height, axis * 180.0 / M_PI);
      const double max_offset = refine ? 1e-3 : 8e-3;
      const double max_angle = (refine ? 0.05 : 0.4) * M_PI / 180.0;
      EXPECT_LT(offset, max_offset) << name;
      EXPECT_LT(tilt, max_angle) << name;
      EXPECT_LT(height, max_offset) << name;
      EXPECT_LT(axis, max_angle) << name;
    }
  }
}

TEST(ObstacleDetector, RealFramesLaptopAndBoxOnTheCarpet) {
  const fs::path dir = test::real_fixtures();
  HURDLE_REAL_FIXTURES_OR_SKIP(dir);
  DetectorOptions opt;
  opt.keep_clouds = true;
  ObstacleDetector det(opt);
  for (const std::string stem : {"frame_20121214T142255.814212", "frame_20121214T142256.068683"}) {
    const datasets::Frame f = datasets::read_pcd(dir / (stem + ".pcd"));
    const FrameObstacles r = det.detect(f);
    ASSERT_TRUE(r.floor.found) << stem;
    EXPECT_NEAR(r.X_WC.translation().z(), 0.72, 0.15) << "camera height above the carpet";
    // The laptop and the box stand 0.6-0.7 m ahead of the camera's foot (x of the floor frame);
    // objects cut by the image border (chair base, furniture) lie farther or to the side.
    int laptops = 0, boxes = 0;
    for (const auto& ob : r.obstacles) {
      const double h = ob.box.top();
      std::printf(
          "  %s: obstacle %s, %d points, height %.3f m, size %.3f x %.3f, at (%.2f, %.2f)\n",
          stem.c_str(), ob.kind, ob.points, h, ob.box.size.x(), ob.box.size.y(), ob.box.center.x(),
          ob.box.center.y());
      const bool near = ob.box.center.x() < 0.8 && std::abs(ob.box.center.y()) < 0.35;
      if (near && std::abs(h - 0.24) < 0.03) ++laptops;
      if (near && std::abs(h - 0.09) < 0.02) ++boxes;
      EXPECT_GT(h, 0.03);  // the carpet is never an obstacle
      for (const auto* set : {&ob.cloud, &ob.strip}) {
        for (const auto& p : *set) {
          bool in = false;
          for (const auto& s : ob.ssvs)
            in = in || geometry::distance(geometry::Ssv::point(p, 0), s).distance <= 1e-9;
          ASSERT_TRUE(in);
        }
      }
    }
    EXPECT_EQ(laptops, 1) << stem;
    EXPECT_EQ(boxes, 1) << stem;
  }
}

TEST(ObstacleDetector, BadInput) {
  ObstacleDetector det;
  datasets::Frame f;
  f.depth = datasets::DepthImage(640, 480);  // all invalid
  FrameObstacles r = det.detect(f);
  EXPECT_TRUE(r.obstacles.empty());
  EXPECT_EQ(r.note, "no valid depth in the frame");
  for (float& z : f.depth.depth_m) z = std::nanf("");
  EXPECT_TRUE(det.detect(f).obstacles.empty());
  for (float& z : f.depth.depth_m) z = std::numeric_limits<float>::infinity();
  EXPECT_TRUE(det.detect(f).obstacles.empty());
  // A wall filling the view, no floor: one huge obstacle, finite, holding every pixel.
  for (float& z : f.depth.depth_m) z = 1.0f;
  f.X_WC = kPath.pose_at(0.0);
  r = det.detect(f);
  EXPECT_FALSE(r.floor.found);
  ASSERT_EQ(r.obstacles.size(), 1u);
  EXPECT_EQ(r.obstacles[0].points, r.valid_points);
  EXPECT_GT(r.obstacles[0].box.size.y(), 1.0);  // the wall is over a metre wide at 1 m
  for (const auto& s : r.obstacles[0].ssvs) {
    EXPECT_TRUE(std::isfinite(s.radius()));
    for (int i = 0; i < s.vertex_count(); ++i) EXPECT_TRUE(s.vertex(i).allFinite());
  }
  // A pose that is not a rigid motion, or farther than 10 km: a clear error naming it.
  auto message = [&] {
    try {
      det.detect(f);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const Eigen::Isometry3d good = *f.X_WC;
  f.X_WC->translation().x() = 1e8;
  EXPECT_NE(message().find("camera position within 10000 m"), std::string::npos) << message();
  f.X_WC->translation().x() = std::nan("");
  EXPECT_NE(message().find("camera position"), std::string::npos) << message();
  f.X_WC = good;
  f.X_WC->linear() *= 1.5;  // a quaternion used without normalising
  EXPECT_NE(message().find("orthonormal"), std::string::npos) << message();
  f.X_WC->linear() = good.linear() * Eigen::Vector3d(1, 1, -1).asDiagonal();  // a reflection
  EXPECT_NE(message().find("det R"), std::string::npos) << message();
  f.X_WC = good;
  // Wrong sizes and intrinsics.
  f.depth = datasets::DepthImage(320, 240);
  EXPECT_THROW(det.detect(f), std::invalid_argument);
  f.intrinsics.fx = 0;
  EXPECT_THROW(det.detect(f), std::invalid_argument);
  DetectorOptions bad;
  bad.stride = 0;
  EXPECT_THROW(ObstacleDetector{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace hurdle::perception
