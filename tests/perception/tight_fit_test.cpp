// How tight the perceived SSVs are around what was measured, on the recorded fixture frames and
// on synthetic frames with the Kinect sensor model: the SSV union's top above the measured box's
// height, its extent beyond the box along the box's own axes, and its volume against the box's.
// Prints one table; asserts that every measured point is inside and the tightness targets.

#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "datasets/embree_scene.hpp"
#include "datasets/io.hpp"
#include "datasets/scene.hpp"
#include "datasets/sensor_model.hpp"
#include "geometry/distance.hpp"
#include "perception/tracker.hpp"
#include "tests/real_fixtures.hpp"

namespace hurdle::perception {
namespace {

using Eigen::Vector3d;
namespace fs = std::filesystem;

struct Tightness {
  double top_above = 0.0;           // SSV top - box top [m]
  double beyond[4] = {0, 0, 0, 0};  // SSV extent beyond the box: -x, +x, -y, +y [m]
  double extent_x = 0.0;            // SSV extent along the box's x [m]
  double volume_ratio = 0.0;        // fit volume / box volume
  double worst_beyond() const { return std::max({beyond[0], beyond[1], beyond[2], beyond[3]}); }
};

// The SSVs' support along unit direction e: the largest e . x over the union.
double support(const std::vector<geometry::Ssv>& ssvs, const Vector3d& e) {
  double s = -1e9;
  for (const auto& v : ssvs) {
    for (int i = 0; i < v.vertex_count(); ++i) s = std::max(s, e.dot(v.vertex(i)) + v.radius());
  }
  return s;
}

Tightness tightness(const std::vector<geometry::Ssv>& ssvs, double volume,
                    const geometry::GravityAlignedBox& box, const FloorPlane& floor) {
  Tightness t;
  // Heights above the floor: the support along the floor's normal, plus its offset.
  t.top_above =
      support(ssvs, floor.normal) + floor.offset - floor.height(box.center) - 0.5 * box.size.z();
  const Vector3d ex(std::cos(box.yaw), std::sin(box.yaw), 0.0), ey(-ex.y(), ex.x(), 0.0);
  const double cx = ex.dot(box.center), cy = ey.dot(box.center);
  t.beyond[0] = support(ssvs, -ex) + cx - 0.5 * box.size.x();
  t.beyond[1] = support(ssvs, ex) - cx - 0.5 * box.size.x();
  t.beyond[2] = support(ssvs, -ey) + cy - 0.5 * box.size.y();
  t.beyond[3] = support(ssvs, ey) - cy - 0.5 * box.size.y();
  t.extent_x = support(ssvs, ex) + support(ssvs, -ex);
  t.volume_ratio = volume / (box.size.x() * box.size.y() * box.size.z());
  return t;
}

void print_row(const char* name, const geometry::GravityAlignedBox& box, const char* kind,
               std::size_t ssvs, const Tightness& t) {
  std::printf(
      "  %-34s box %.3f; %.3f x %.3f | %-8s %zu SSVs | top %.3f (+%.3f) | extent x %.3f | "
      "beyond -x %.3f +x %.3f -y %.3f +y %.3f | volume / box %.2f\n",
      name, box.size.z(), box.size.x(), box.size.y(), kind, ssvs, box.top() + t.top_above,
      t.top_above, t.extent_x, t.beyond[0], t.beyond[1], t.beyond[2], t.beyond[3], t.volume_ratio);
}

// The same obstacle fitted without its unseen points: how much the dropout fill adds.
void print_without_unseen(const DetectedObstacle& ob, const FloorPlane& floor,
                          const DetectorOptions& opt) {
  FitOptions f = opt.fit_options();
  f.include_unseen = false;
  ObstaclePoints in;
  in.measured = ob.cloud;
  in.strip = ob.strip;
  in.range = ob.range;
  const ObstacleFit fit = fit_obstacle(in, floor, f);
  const std::string name = "  without its " + std::to_string(ob.unseen.size()) + " unseen";
  print_row(name.c_str(), fit.box, fit.kind, fit.ssvs.size(),
            tightness(fit.ssvs, fit.volume, fit.box, floor));
}

void expect_inside(const std::vector<Vector3d>& pts, const std::vector<geometry::Ssv>& ssvs,
                   const char* name) {
  int outside = 0;
  for (const auto& p : pts) {
    bool in = false;
    for (const auto& s : ssvs)
      in = in || geometry::distance(geometry::Ssv::point(p, 0), s).distance <= 1e-9;
    outside += !in;
  }
  EXPECT_EQ(outside, 0) << name;
}

datasets::Frame render(const datasets::EmbreeScene& es, const Eigen::Isometry3d& X_WC, double t,
                       unsigned seed) {
  datasets::Frame f;
  f.timestamp = t;
  f.X_WC = X_WC;
  std::vector<float> incidence;
  f.depth = es.render(f.intrinsics, X_WC, nullptr, &incidence);
  std::mt19937 rng(seed);
  datasets::SensorModel::kinect().apply(f.depth, incidence, f.intrinsics, rng);
  return f;
}

// The targets: SSV top at most 3 cm above the measured box, at most 5 cm beyond it on each side,
// at most 3 times its volume. Each row prints all three; the tests assert those that are met
// (docs/tight_fits.md says why the others are not).
constexpr double kTopTarget = 0.03, kBeyondTarget = 0.05, kVolumeTarget = 3.0;

TEST(TightFit, RecordedFramesLaptopAndBox) {
  const fs::path dir = test::real_fixtures();
  HURDLE_REAL_FIXTURES_OR_SKIP(dir);
  DetectorOptions opt;
  opt.keep_clouds = true;
  opt.shadow_baselines = {-0.05, 0.025};
  ObstacleDetector det(opt);
  for (const std::string stem : {"frame_20121214T142255.814212", "frame_20121214T142256.068683"}) {
    const FrameObstacles r = det.detect(datasets::read_pcd(dir / (stem + ".pcd")));
    int found = 0;
    for (const auto& ob : r.obstacles) {
      const bool near = ob.box.center.x() < 0.8 && std::abs(ob.box.center.y()) < 0.35;
      const double h = ob.box.top();
      const char* what = near && std::abs(h - 0.24) < 0.03   ? "laptop"
                         : near && std::abs(h - 0.09) < 0.02 ? "box"
                                                             : nullptr;
      if (!what) continue;
      ++found;
      const std::string name = stem.substr(15) + " " + what;
      const Tightness t = tightness(ob.ssvs, ob.volume, ob.box, r.floor);
      print_row(name.c_str(), ob.box, ob.kind, ob.ssvs.size(), t);
      print_without_unseen(ob, r.floor, opt);
      expect_inside(ob.cloud, ob.ssvs, name.c_str());
      expect_inside(ob.strip, ob.ssvs, name.c_str());
      expect_inside(ob.unseen, ob.ssvs, name.c_str());
      if (std::string(what) == "box") {
        EXPECT_STREQ(ob.kind, "slab") << name;
        EXPECT_LE(t.top_above, kTopTarget) << name;
        EXPECT_LE(t.volume_ratio, kVolumeTarget) << name;
        if (ob.unseen.empty()) {
          EXPECT_LE(t.worst_beyond(), kBeyondTarget) << name;
        }
        // Without the slab (as before it) the best single SSV or set is far looser.
        DetectorOptions no_slab = opt;
        no_slab.slab = false;
        ObstaclePoints in;
        in.measured = ob.cloud;
        in.strip = ob.strip;
        in.unseen = ob.unseen;
        in.range = ob.range;
        const ObstacleFit loose = fit_obstacle(in, r.floor, no_slab.fit_options());
        EXPECT_GT(loose.volume, 1.5 * ob.volume) << name;
      }
    }
    EXPECT_EQ(found, 2) << stem;
  }
}

// exp1's box and exp2's prism, one Kinect frame each from the head camera 1.8 m before them.
TEST(TightFit, SyntheticExp1AndExp2OneFrame) {
  const datasets::CameraPath path{Vector3d(-0.6, 0.0, 1.75)};
  DetectorOptions opt;
  opt.keep_clouds = true;
  ObstacleDetector det(opt);
  for (const char* name : {"exp1", "exp2"}) {
    const datasets::EmbreeScene es(datasets::builtin_scene(name));
    for (unsigned seed = 1; seed <= 3; ++seed) {
      const FrameObstacles r = det.detect(render(es, path.pose_at(0.1 * seed), 0.0, seed));
      ASSERT_EQ(r.obstacles.size(), 1u) << name;
      const auto& ob = r.obstacles[0];
      const Tightness t = tightness(ob.ssvs, ob.volume, ob.box, r.floor);
      const std::string row = std::string(name) + ", Kinect, seed " + std::to_string(seed);
      print_row(row.c_str(), ob.box, ob.kind, ob.ssvs.size(), t);
      print_without_unseen(ob, r.floor, opt);
      expect_inside(ob.cloud, ob.ssvs, row.c_str());
      expect_inside(ob.strip, ob.ssvs, row.c_str());
      expect_inside(ob.unseen, ob.ssvs, row.c_str());
    }
  }
}

// The course walked by the head camera, tracked: the merged views' SSVs, which reach the
// collision environment (the tracker's default: the newest view's unseen points). The rows with
// TrackerOptions::carve_unseen keep the unseen points of earlier views that no later view saw
// past: space the camera never saw, legitimately inside, and larger than the targets allow.
void course_tracked(bool carve_unseen) {
  const datasets::EmbreeScene es(datasets::builtin_scene("course"));
  const datasets::CameraPath path{Vector3d(-0.6, 0.0, 1.75)};
  DetectorOptions dopt;
  dopt.keep_clouds = true;
  ObstacleDetector detector(dopt);
  TrackerOptions topt;
  topt.fit = dopt.fit_options();
  topt.carve_unseen = carve_unseen;
  ObstacleTracker tracker(topt);
  FloorPlane floor;
  // Two seconds of the walk's path at 30 Hz; under the sanitizers (about ten times slower) at
  // 10 Hz, which checks memory, not the tightness figures.
#if defined(HURDLE_SANITIZED)
  constexpr int kFrames = 20;
#else
  constexpr int kFrames = 60;
#endif
  for (int i = 0; i < kFrames; ++i) {
    const double t = i * 2.0 / kFrames;
    const FrameObstacles r = detector.detect(render(es, path.pose_at(t), t, 10 + i));
    floor = r.floor;
    tracker.update(r);
  }
  const auto env = tracker.environment();
  ASSERT_EQ(env.size(), 2u);
  for (const auto& tr : env) {
    const char* name = tr.box.center.x() < 2.0
                           ? (carve_unseen ? "course exp1 box, tracked, unseen kept"
                                           : "course exp1 box, tracked")
                           : (carve_unseen ? "course exp2 prism, tracked, unseen kept"
                                           : "course exp2 prism, tracked");
    const Tightness t = tightness(tr.ssvs, tr.volume, tr.box, floor);
    print_row(name, tr.box, tr.kind, tr.ssvs.size(), t);
    expect_inside(tr.cloud, tr.ssvs, name);
    expect_inside(tr.strip, tr.ssvs, name);
    expect_inside(tr.unseen, tr.ssvs, name);
    if (tr.box.center.x() < 2.0 && !carve_unseen) {
      EXPECT_LE(t.volume_ratio, kVolumeTarget) << name;
    }
  }
}

TEST(TightFit, SyntheticCourseTracked) {
  course_tracked(false);
  course_tracked(true);
}

}  // namespace
}  // namespace hurdle::perception
