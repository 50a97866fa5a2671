#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "datasets/embree_scene.hpp"
#include "datasets/scene.hpp"
#include "datasets/sensor_model.hpp"
#include "geometry/distance.hpp"
#include "perception/tracker.hpp"

namespace hurdle::perception {
namespace {

using Eigen::Vector3d;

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

// Walking the course: both obstacles get one stable id each, the box is kept once it is too
// near to be seen, and the collision environment follows the updates.
TEST(ObstacleTracker, CourseStableIdsKeptNearTheFeet) {
  const datasets::EmbreeScene es(datasets::builtin_scene("course"));
  const datasets::CameraPath path{Vector3d(-0.6, 0.0, 1.75)};
  DetectorOptions dopt;
  dopt.keep_clouds = true;
  ObstacleDetector detector(dopt);
  TrackerOptions topt;
  topt.fit = dopt.fit_options();
  TrackerOptions forgetful = topt;  // the same without keeping what is near the feet
  forgetful.keep_near_feet = 0.0;
  ObstacleTracker tracker(topt), plain(forgetful), blind(forgetful);
  geometry::CollisionEnvironment env;
  env.add_segment("foot", {geometry::Ssv::line({0, 0, 0}, {0.2, 0, 0}, 0.03)});
  std::set<geometry::ObstacleId> added;
  constexpr int kFrames = 90;
  int last_seen_box = -1;
  for (int i = 0; i < kFrames; ++i) {
    const double t = i / 30.0;
    const FrameObstacles r = detector.detect(render(es, path.pose_at(t), t, 10 + i));
    for (const auto& ob : r.obstacles) {
      if (std::abs(ob.box.center.x() - 1.2) < 0.2) last_seen_box = i;
    }
    const EnvironmentUpdate up = tracker.update(r);
    plain.update(r);
    // As without a pose: every frame counts as looking (and none carves).
    FrameObstacles no_depths = r;
    no_depths.seen = SeenDepth{};
    blind.update(no_depths);
    for (const auto& a : up.added) EXPECT_TRUE(added.insert(a.id).second);
    up.apply(env);
    EXPECT_EQ(env.obstacle_count(), static_cast<int>(tracker.environment().size()));
  }
  EXPECT_EQ(added.size(), 2u);
  const auto final_env = tracker.environment();
  ASSERT_EQ(final_env.size(), 2u);
  // The box left the view: unseen for more frames than a track survives unseen...
  ASSERT_GE(last_seen_box, 0);
  EXPECT_GE(kFrames - 1 - last_seen_box, topt.remove_after);
  auto has_box = [](const std::vector<TrackedObstacle>& tracks) {
    for (const auto& t : tracks) {
      if (std::abs(t.box.center.x() - 1.2) < 0.1) return true;
    }
    return false;
  };
  EXPECT_TRUE(has_box(final_env));  // ...and is still there, near the feet,
  // which a tracker that keeps nothing near the feet also keeps, the box being out of view (its
  // misses count only where a frame looked at it), and drops where every frame counts.
  EXPECT_TRUE(has_box(plain.environment()));
  EXPECT_FALSE(has_box(blind.environment()));
  for (const auto& t : final_env) {
    EXPECT_GT(t.hits, 5);
    if (std::abs(t.box.center.x() - 1.2) < 0.1) {
      EXPECT_NEAR(t.box.top(), 0.161, 0.03);  // Kinect noise and flying pixels add up to ~2 cm
    }
  }
}

// Least-squares slope over time of a value, for the figures printed beside the tracker's.
double slope_of(const std::vector<std::pair<double, double>>& tv) {
  double mt = 0.0, mv = 0.0;
  for (const auto& [t, v] : tv) {
    mt += t;
    mv += v;
  }
  mt /= static_cast<double>(tv.size());
  mv /= static_cast<double>(tv.size());
  double stt = 0.0, stv = 0.0;
  for (const auto& [t, v] : tv) {
    stt += (t - mt) * (t - mt);
    stv += (t - mt) * (v - mv);
  }
  return stv / stt;
}

// What one walk along the course gives for exp1's box, fused and as the union of 1 cm cells.
struct CourseRun {
  Vector3d fused_error, union_error;  // box depth, width, height - the true ones [m]
  double enclosed = 0.0;              // of the true surface the views saw, inside the SSVs
  int seen_samples = 0;
  double static_speed = 0.0;  // [m/s] the largest of both static tracks over the walk
  double centre_speed = 0.0;  // [m/s] the same from the detected centres, as before
  std::size_t confirmed = 0;
  double prism_enclosed = 0.0;  // exp2's prism: of the true surface its views saw, inside
};

// The course walked by the head camera with the Kinect model (render seeds seed_base + frame):
// the fused exp1 box against the scene's true box (datasets' course), its SSVs against the
// Embree ground truth of what the views saw, both static obstacles' velocity at every frame once
// a track has a full window of 15 detections. The union of 1 cm cells (TrackerOptions::fuse off,
// as before fusion) runs on the same detections for comparison.
CourseRun walk_course(unsigned seed_base) {
  const datasets::Scene scene = datasets::builtin_scene("course");
  const datasets::EmbreeScene es(scene);
  const datasets::SceneObstacle& truth = scene.obstacles[0];  // exp1's box
  EXPECT_EQ(truth.shape.kind, datasets::ShapeKind::kBox);
  const datasets::CameraPath path{Vector3d(-0.6, 0.0, 1.75)};
  DetectorOptions dopt;
  dopt.keep_clouds = true;
  ObstacleDetector detector(dopt);
  TrackerOptions topt;
  topt.fit = dopt.fit_options();
  TrackerOptions union_options = topt;
  union_options.fuse = false;
  ObstacleTracker tracker(topt), union_tracker(union_options);
  const std::vector<Vector3d> samples = es.surface_samples(truth.id, 20000, 7);
  std::vector<char> seen(samples.size(), 0);
  const datasets::SceneObstacle& prism = scene.obstacles[1];  // exp2's
  const std::vector<Vector3d> prism_samples = es.surface_samples(prism.id, 20000, 8);
  std::vector<char> prism_seen(prism_samples.size(), 0);
  CourseRun run;
  // Per track id, its detected centres, for the velocity as it was (least squares over 15).
  std::map<geometry::ObstacleId, std::vector<std::pair<double, Vector3d>>> centres;
  double fused_ms = 0.0, union_ms = 0.0;  // in update(), for the figures printed
  for (int i = 0; i < 90; ++i) {
    const double t = i / 30.0;
    const datasets::Frame f = render(es, path.pose_at(t), t, seed_base + i);
    const FrameObstacles r = detector.detect(f);
    const auto t0 = std::chrono::steady_clock::now();
    tracker.update(r);
    const auto t1 = std::chrono::steady_clock::now();
    union_tracker.update(r);
    const auto t2 = std::chrono::steady_clock::now();
    fused_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
    union_ms += std::chrono::duration<double, std::milli>(t2 - t1).count();
    for (const auto& tr : tracker.tracks()) {
      if (tr.history.size() < 15 || tr.last_seen != t) continue;
      run.static_speed = std::max(run.static_speed, tr.velocity.norm());
      auto& c = centres[tr.id];
      c.clear();
      for (const auto& s : tr.history) c.emplace_back(s.t, s.center);
      std::vector<std::pair<double, double>> cx, cy;
      for (const auto& [ts, p] : c) {
        cx.emplace_back(ts, p.x());
        cy.emplace_back(ts, p.y());
      }
      run.centre_speed = std::max(run.centre_speed, std::hypot(slope_of(cx), slope_of(cy)));
    }
    if (i % 3 != 0) continue;
    // The true surface each view that detected the obstacle saw (Embree: inside the image, not
    // occluded); visible() keeps the samples' order.
    auto mark = [&](const datasets::SceneObstacle& o, const std::vector<Vector3d>& all,
                    std::vector<char>& marks) {
      bool detected = false;
      for (const auto& ob : r.obstacles)
        detected = detected || (ob.box.center - o.X_WO.translation()).head<2>().norm() < 0.2;
      if (!detected) return;
      const auto visible = es.visible(all, f.intrinsics, *f.X_WC);
      for (std::size_t j = 0, k = 0; j < all.size() && k < visible.size(); ++j) {
        if (all[j] == visible[k]) {
          marks[j] = 1;
          ++k;
        }
      }
    };
    mark(truth, samples, seen);
    mark(prism, prism_samples, prism_seen);
  }
  run.confirmed = tracker.environment().size();
  std::printf("  seeds %u+: update() %.2f ms per frame fused, %.2f ms as the union of cells\n",
              seed_base, fused_ms / 90.0, union_ms / 90.0);
  auto find_box = [&](const ObstacleTracker& tr) -> const TrackedObstacle* {
    for (const auto& t : tr.tracks()) {
      if ((t.box.center - truth.X_WO.translation()).head<2>().norm() < 0.1) return &t;
    }
    return nullptr;
  };
  const TrackedObstacle* fused = find_box(tracker);
  const TrackedObstacle* merged = find_box(union_tracker);
  if (!fused || !merged) {
    ADD_FAILURE() << "exp1's box is not tracked";
    return run;
  }
  // The true box is yaw 0: depth along x, width along y. Compare the footprints' short and long
  // sides, whatever yaw the fit chose.
  const double true_depth = std::min(truth.shape.size.x(), truth.shape.size.y());
  const double true_width = std::max(truth.shape.size.x(), truth.shape.size.y());
  const double true_height = truth.shape.size.z();
  auto report = [&](const char* name, const TrackedObstacle& t) {
    const double depth = std::min(t.box.size.x(), t.box.size.y());
    const double width = std::max(t.box.size.x(), t.box.size.y());
    std::printf(
        "  seeds %u+: %-20s depth %.4f (true %.3f) width %.4f (true %.3f) height %.4f (true "
        "%.3f), %d points\n",
        seed_base, name, depth, true_depth, width, true_width, t.box.top(), true_height, t.points);
    return Vector3d(depth - true_depth, width - true_width, t.box.top() - true_height);
  };
  run.fused_error = report("exp1 box, fused", *fused);
  run.union_error = report("exp1 box, 1 cm union", *merged);
  // Of the marked samples, how many lie inside the SSVs; and how many were marked.
  auto inside = [](const std::vector<Vector3d>& all, const std::vector<char>& marks,
                   const std::vector<geometry::Ssv>& ssvs, int& marked) {
    int in = 0;
    marked = 0;
    for (std::size_t j = 0; j < all.size(); ++j) {
      if (!marks[j]) continue;
      ++marked;
      for (const auto& s : ssvs) {
        if (geometry::distance(geometry::Ssv::point(all[j], 0.0), s).distance <= 1e-9) {
          ++in;
          break;
        }
      }
    }
    return in;
  };
  const int in = inside(samples, seen, fused->ssvs, run.seen_samples);
  run.enclosed = run.seen_samples ? static_cast<double>(in) / run.seen_samples : 0.0;
  for (const auto* tr : {&tracker, &union_tracker}) {
    for (const auto& t : tr->tracks()) {
      if ((t.box.center - prism.X_WO.translation()).head<2>().norm() > 0.2) continue;
      int marked = 0;
      const int prism_in = inside(prism_samples, prism_seen, t.ssvs, marked);
      const double f = marked ? static_cast<double>(prism_in) / marked : 0.0;
      if (tr == &tracker) run.prism_enclosed = f;
      std::printf(
          "  seeds %u+: exp2 prism, %-12s box height %.4f (true %.3f), %d of %d seen samples "
          "inside (%.5f)\n",
          seed_base, tr == &tracker ? "fused" : "1 cm union", t.box.top(), prism.shape.size.z(),
          prism_in, marked, f);
    }
  }
  std::printf(
      "  seeds %u+: %d of %d seen true surface samples inside the fused SSVs (%.5f, %s); static "
      "tracks' largest speed %.4f m/s (from the detected centres %.4f m/s)\n",
      seed_base, in, run.seen_samples, run.enclosed, fused->kind, run.static_speed,
      run.centre_speed);
  return run;
}

// The tracker's targets on the course: the fused box within 1.5 cm of the true depth, width and
// height, nearer than the union of cells; both static obstacles under 0.02 m/s at every frame;
// at least 99.9 % of the true surface the views saw inside the SSVs. Chosen on other walks:
// TrackerOptions::fusion_min_view_fraction on render seeds 10+, the velocity's rule on 1000+;
// this walk, 2000+, was not used for choosing.
TEST(ObstacleTracker, CourseFusedBoxWithinOneAndAHalfCentimetresAndStill) {
  const CourseRun run = walk_course(2000);
  EXPECT_EQ(run.confirmed, 2u);
  EXPECT_LE(run.fused_error.cwiseAbs().maxCoeff(), 0.015);
  EXPECT_LT(run.fused_error.cwiseAbs().maxCoeff(), run.union_error.cwiseAbs().maxCoeff());
  EXPECT_LT(run.static_speed, 0.02);
  EXPECT_GT(run.seen_samples, 500);
  EXPECT_GE(run.enclosed, 0.999);
  EXPECT_GE(run.prism_enclosed, 0.999);
}

TEST(ObstacleTracker, FollowsAMovingObstacle) {
  const std::string json =
      R"({"obstacles": [{"id": 1, "shape": "cylinder", "radius": 0.1, "height": 0.4,
      "position": [2.0, 0.6, 0], "velocity": [0, -0.4, 0], "move_from": 0}]})";
  const datasets::Scene scene = datasets::parse_scene(json, "moving", ".");
  datasets::CameraPath still{Vector3d(0.0, 0.0, 1.75)};
  still.speed = 0.0;
  DetectorOptions dopt;
  dopt.keep_clouds = true;
  ObstacleDetector detector(dopt);
  ObstacleTracker tracker;
  std::set<geometry::ObstacleId> ids;
  for (int i = 0; i < 45; ++i) {
    const double t = i / 15.0;
    const datasets::EmbreeScene es(scene, t);
    const FrameObstacles r = detector.detect(render(es, still.pose_at(t), t, i));
    tracker.update(r);
    for (const auto& tr : tracker.environment()) ids.insert(tr.id);
  }
  EXPECT_EQ(ids.size(), 1u);
  const auto env = tracker.environment();
  ASSERT_EQ(env.size(), 1u);
  std::printf("  moving cylinder: velocity (%.4f, %.4f) m/s, true (0, -0.4)\n", env[0].velocity.x(),
              env[0].velocity.y());
  EXPECT_NEAR(env[0].velocity.y(), -0.4, 0.05);
  EXPECT_NEAR(env[0].velocity.x(), 0.0, 0.05);
  EXPECT_NEAR(env[0].box.center.y(), 0.6 - 0.4 * 44 / 15.0, 0.08);
}

// Slower than TrackerOptions::moving_speed a track's views are merged, but its velocity is still
// measured: a box sliding sideways at 0.1 m/s (matching a view against the merged ones instead
// would see it standing still, the merged trail beside every view).
TEST(ObstacleTracker, SlowObstacleVelocityIsMeasured) {
  const std::string json =
      R"({"obstacles": [{"id": 1, "shape": "box", "size": [0.3, 0.3, 0.3],
      "position": [2.0, 0.3, 0], "yaw": 0.4, "velocity": [0, -0.1, 0], "move_from": 0}]})";
  const datasets::Scene scene = datasets::parse_scene(json, "slow", ".");
  datasets::CameraPath still{Vector3d(0.0, 0.0, 1.75)};
  still.speed = 0.0;
  DetectorOptions dopt;
  dopt.keep_clouds = true;
  ObstacleDetector detector(dopt);
  ObstacleTracker tracker;
  for (int i = 0; i < 45; ++i) {
    const double t = i / 15.0;
    const datasets::EmbreeScene es(scene, t);
    tracker.update(detector.detect(render(es, still.pose_at(t), t, i)));
  }
  const auto env = tracker.environment();
  ASSERT_EQ(env.size(), 1u);
  std::printf("  slow box: velocity (%.4f, %.4f) m/s, true (0, -0.1)\n", env[0].velocity.x(),
              env[0].velocity.y());
  EXPECT_NEAR(env[0].velocity.y(), -0.1, 0.03);
  EXPECT_NEAR(env[0].velocity.x(), 0.0, 0.03);
}

// A detection of a face about 2 m ahead from its cloud: the point count, the cloud's box, a
// sphere around it and the range.
void finish_face_detection(DetectedObstacle& ob) {
  ob.points = static_cast<int>(ob.cloud.size());
  std::vector<geometry::Ssv> pts;
  for (const auto& p : ob.cloud) pts.push_back(geometry::Ssv::point(p, 0.0));
  ob.box = geometry::gravity_aligned_box(pts);
  ob.ssvs = {geometry::Ssv::point(ob.box.center, 0.4)};
  ob.range = 2.3;
}

// The fusion itself, without the detector: a flat face 2 m ahead seen in 20 views, each with the
// Kinect's depth noise along its rays (sigma = 1.425e-3 r^2, 0.6 cm here). The fused surface lies
// within a fraction of the noise of the true plane, and its box is thin; the union of cells keeps
// every view's noise.
TEST(ObstacleTracker, FusedViewsAverageTheDepthNoise) {
  std::mt19937 rng(11);
  std::normal_distribution<double> gauss(0.0, 1.0);
  TrackerOptions fused_options, union_options;
  union_options.fuse = false;
  ObstacleTracker fused(fused_options), merged(union_options);
  const double kFace = 2.0;  // [m] the face's x
  double raw_sq = 0.0;
  int raw_n = 0;
  for (int v = 0; v < 20; ++v) {
    FrameObstacles f;
    f.timestamp = v / 30.0;
    f.X_WC.translation() = Vector3d(0.01 * v, 0.0, 1.0);  // walking towards the face
    const Vector3d c = f.X_WC.translation();
    DetectedObstacle ob;
    for (double y = -0.15; y <= 0.15; y += 0.008) {
      for (double z = 0.1; z <= 0.4; z += 0.008) {
        const Vector3d p(kFace, y, z);
        const double r = (p - c).norm();
        const double e = 1.425e-3 * r * r * gauss(rng);
        const Vector3d q = p + e * (p - c) / r;
        raw_sq += (q.x() - kFace) * (q.x() - kFace);
        ++raw_n;
        ob.cloud.push_back(q);
      }
    }
    finish_face_detection(ob);
    f.obstacles = {ob};
    fused.update(f);
    merged.update(f);
  }
  ASSERT_EQ(fused.tracks().size(), 1u);
  ASSERT_EQ(merged.tracks().size(), 1u);
  const TrackedObstacle& t = fused.tracks()[0];
  EXPECT_TRUE(t.fused);
  EXPECT_EQ(t.views, 20);
  double sq = 0.0;
  for (const auto& p : t.cloud) sq += (p.x() - kFace) * (p.x() - kFace);
  const double raw_rms = std::sqrt(raw_sq / raw_n), fused_rms = std::sqrt(sq / t.cloud.size());
  const double fused_depth = std::min(t.box.size.x(), t.box.size.y());
  const double union_depth =
      std::min(merged.tracks()[0].box.size.x(), merged.tracks()[0].box.size.y());
  std::printf(
      "  flat face: raw noise rms %.4f m, fused surface rms %.4f m (%zu points); box depth fused "
      "%.4f m, union %.4f m\n",
      raw_rms, fused_rms, t.cloud.size(), fused_depth, union_depth);
  EXPECT_GT(t.cloud.size(), 300u);
  EXPECT_LT(fused_rms, 0.3 * raw_rms);
  EXPECT_LT(fused_depth, 0.5 * union_depth);
  // The union's depth holds the noise of every view: some 6 sigma and more.
  EXPECT_GT(union_depth, 4.0 * raw_rms);
}

// A fused face's newest unseen points (TrackerOptions::carve_fused): one in front of the face
// (its cell fused as free space) and one behind it on its ray from the camera (the ray crossed
// the face first) are dropped; one behind the face's bottom edge on a ray that passes below
// it, and one beside it, where no view fused anything, are kept. With carve_fused off all
// four stay.
TEST(ObstacleTracker, UnseenPointsThatTheFusedSurfaceContradictsAreCarved) {
  const Vector3d camera(0.0, 0.0, 1.0);
  const double kFace = 2.0;                          // [m] the face's x
  auto on_ray = [&](double y, double z, double x) {  // the point at x on the ray to (kFace, y, z)
    const Vector3d p(kFace, y, z);
    return Vector3d(camera + (x / kFace) * (p - camera));
  };
  const Vector3d in_front = on_ray(0.0, 0.25, kFace - 0.02);
  const Vector3d behind = on_ray(0.02, 0.25, kFace + 0.08);
  const Vector3d below = on_ray(-0.05, 0.04, kFace + 0.05);
  const Vector3d beside(kFace + 0.05, 0.6, 0.25);
  auto run = [&](bool carve_fused) {
    TrackerOptions options;
    options.carve_fused = carve_fused;
    ObstacleTracker tracker(options);
    for (int v = 0; v < 12; ++v) {
      FrameObstacles f;
      f.timestamp = v / 30.0;
      f.X_WC.translation() = camera;
      DetectedObstacle ob;
      for (double y = -0.15; y <= 0.15; y += 0.008) {
        for (double z = 0.1; z <= 0.4; z += 0.008) ob.cloud.emplace_back(kFace, y, z);
      }
      if (v == 11) ob.unseen = {in_front, behind, below, beside};
      finish_face_detection(ob);
      f.obstacles = {ob};
      tracker.update(f);
    }
    EXPECT_EQ(tracker.tracks().size(), 1u);
    EXPECT_TRUE(tracker.tracks().at(0).fused);
    return tracker.tracks().at(0).unseen;
  };
  const std::vector<Vector3d> carved = run(true);
  ASSERT_EQ(carved.size(), 2u);
  EXPECT_TRUE(carved[0].isApprox(below)) << carved[0].transpose();
  EXPECT_TRUE(carved[1].isApprox(beside)) << carved[1].transpose();
  EXPECT_EQ(run(false).size(), 4u);
}

// Points far from the origin (a corrupt pose, a source other than the detector) stay out of the
// cell maps: their cell indices would overflow an int. Far ranges bound the fusion band, so a
// view at 500 m costs what one at 7 m does.
TEST(ObstacleTracker, FarAndNonFinitePointsStayOutOfTheCells) {
  for (const bool fuse : {true, false}) {
    TrackerOptions options;
    options.fuse = fuse;
    options.fusion_min_views = 1;
    ObstacleTracker tracker(options);
    FrameObstacles f;
    f.X_WC.translation() = Vector3d(0.0, 0.0, 1.0);
    DetectedObstacle ob;
    for (int i = 0; i < 16; ++i) {  // 1.3 cm apart: one point per 1 cm cell
      for (int j = 0; j < 16; ++j) ob.cloud.push_back({2.0, -0.1 + 0.013 * i, 0.013 * j});
    }
    const std::size_t near = ob.cloud.size();
    ob.cloud.push_back({1e12, 0.0, 0.1});
    ob.cloud.push_back({-3e9, 1e10, 0.1});
    ob.cloud.push_back({std::nan(""), 0.0, 0.1});
    ob.cloud.push_back({500.0, 0.0, 0.1});  // in range: kept, with a band of 32 cells
    ob.points = static_cast<int>(ob.cloud.size());
    ob.ssvs = {geometry::Ssv::point({2.0, 0.0, 0.1}, 0.2)};
    ob.box = geometry::gravity_aligned_box(ob.ssvs);
    ob.range = 2.3;
    f.obstacles = {ob};
    tracker.update(f);
    ASSERT_EQ(tracker.tracks().size(), 1u) << "fuse " << fuse;
    const TrackedObstacle& t = tracker.tracks()[0];
    for (const auto& p : t.cloud) {
      EXPECT_TRUE(p.allFinite());
      EXPECT_LT(p.cwiseAbs().maxCoeff(), 1e3) << "fuse " << fuse;
    }
    if (!fuse) {
      EXPECT_EQ(t.cloud.size(), near + 1);
    }
    // A camera 1e8 m away: every point out of range of the camera's cells, nothing fused.
    FrameObstacles far = f;
    far.timestamp = 0.1;
    far.X_WC.translation() = Vector3d(1e8, 0.0, 1.0);
    ObstacleTracker other(options);
    other.update(far);
    ASSERT_EQ(other.tracks().size(), 1u);
  }
}

TEST(ObstacleTracker, HysteresisBeforeAddingAndRemoving) {
  ObstacleTracker tracker;
  FrameObstacles with, without;
  DetectedObstacle ob;
  ob.ssvs = {geometry::Ssv::point({3, 0, 0.1}, 0.1)};
  ob.box = geometry::gravity_aligned_box(ob.ssvs);
  ob.points = 100;
  with.obstacles = {ob};
  with.X_WC.translation() = Vector3d(0, 0, 1.75);
  without.X_WC = with.X_WC;
  // Seen once: never sent on.
  with.timestamp = 0.0;
  EXPECT_TRUE(tracker.update(with).added.empty());
  for (int i = 1; i <= 6; ++i) {
    without.timestamp = i * 0.1;
    EXPECT_TRUE(tracker.update(without).removed.empty());
  }
  EXPECT_TRUE(tracker.tracks().empty());
  // Seen twice: added; then unseen (3 m away, not near the feet): removed after 5 misses.
  with.timestamp = 1.0;
  tracker.update(with);
  with.timestamp = 1.1;
  EXPECT_EQ(tracker.update(with).added.size(), 1u);
  int removed_at = -1;
  for (int i = 1; i <= 6; ++i) {
    without.timestamp = 1.1 + i * 0.1;
    if (!tracker.update(without).removed.empty()) removed_at = i;
  }
  EXPECT_EQ(removed_at, 5);
  TrackerOptions bad;
  bad.confirm_after = 0;
  EXPECT_THROW(ObstacleTracker{bad}, std::invalid_argument);
}

// The unseen points of a detection (what its dropouts may hide) go into the track's SSVs but not
// its box, and only the newest view's count: a later view without dropouts drops them.
// A camera at the origin looking along +x of W whose every grid pixel measured `depth`.
SeenDepth seen_everywhere(float depth) {
  SeenDepth s;
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitY();  // the optical x to the right
  R.col(1) = -Eigen::Vector3d::UnitZ();  // y down
  R.col(2) = Eigen::Vector3d::UnitX();   // z forward
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() = R;
  s.X_CW = X_WC.inverse();
  s.width = 64;
  s.height = 48;
  s.fx = s.fy = 50.0;
  s.cx = 31.5;
  s.cy = 23.5;
  s.z.assign(64 * 48, depth);
  return s;
}

TEST(SeenDepth, SeesPastWhatLiesInFrontOfEveryNeighbouringMeasurement) {
  SeenDepth s = seen_everywhere(2.3f);
  // Margin: max(2 cm, 3 sigma at 2.3 m = 2.26 cm).
  EXPECT_TRUE(s.sees_past({2.27, 0.1, 0.1}, 0.02, 1.425e-3));
  EXPECT_FALSE(s.sees_past({2.28, 0.1, 0.1}, 0.02, 1.425e-3));
  EXPECT_FALSE(s.sees_past({2.5, 0.1, 0.1}, 0.02, 1.425e-3));   // behind the measurement
  EXPECT_FALSE(s.sees_past({-1.0, 0.1, 0.1}, 0.02, 1.425e-3));  // behind the camera
  EXPECT_FALSE(s.sees_past({1.0, 5.0, 0.0}, 0.02, 1.425e-3));   // outside the image
  // A pixel without depth next to the projection: not seen past.
  const Eigen::Vector3d p(1.0, 0.0, 0.0);  // projects to (31.5, 23.5)
  EXPECT_TRUE(s.sees_past(p, 0.02, 1.425e-3));
  s.z[static_cast<std::size_t>(24) * 64 + 32] = 0.0f;
  EXPECT_FALSE(s.sees_past(p, 0.02, 1.425e-3));
  EXPECT_FALSE(SeenDepth{}.sees_past(p, 0.02, 1.425e-3));
}

// The measured points lie on the plane x = 2.3 m; taken as the floor (its normal towards the
// camera), rays that reached it carve what lies on them at least three sigma above it.
TEST(SeenDepth, SeesTheFloorPastPointsAboveItOnRaysThatReachedIt) {
  const SeenDepth s = seen_everywhere(2.3f);
  FloorPlane floor;
  floor.normal = -Eigen::Vector3d::UnitX();
  floor.offset = 2.3;
  floor.found = true;
  // 3 sigma at 2.3 m: 2.26 cm.
  EXPECT_TRUE(s.sees_floor_past({2.2, 0.1, 0.1}, floor, 0.02, 1.425e-3));     // 10 cm above it
  EXPECT_TRUE(s.sees_floor_past({2.27, 0.1, 0.1}, floor, 0.02, 1.425e-3));    // 3 cm
  EXPECT_FALSE(s.sees_floor_past({2.285, 0.1, 0.1}, floor, 0.02, 1.425e-3));  // 1.5 cm: noise
  EXPECT_FALSE(s.sees_floor_past({2.4, 0.1, 0.1}, floor, 0.02, 1.425e-3));    // behind it
  EXPECT_FALSE(s.sees_floor_past({1.0, 5.0, 0.0}, floor, 0.02, 1.425e-3));    // outside the image
  FloorPlane above = floor;  // the measured points 5 cm above the floor: not floor
  above.offset = 2.35;
  EXPECT_FALSE(s.sees_floor_past({2.2, 0.1, 0.1}, above, 0.02, 1.425e-3));
  FloorPlane none = floor;
  none.found = false;
  EXPECT_FALSE(s.sees_floor_past({2.2, 0.1, 0.1}, none, 0.02, 1.425e-3));
  SeenDepth gap = s;  // a dropout next to the projection
  gap.z[static_cast<std::size_t>(24) * 64 + 32] = 0.0f;
  EXPECT_FALSE(gap.sees_floor_past({1.0, 0.0, 0.0}, floor, 0.02, 1.425e-3));
  EXPECT_TRUE(s.sees_floor_past({1.0, 0.0, 0.0}, floor, 0.02, 1.425e-3));
}

TEST(SeenDepth, SeesWhatIsInViewAndNotBehindANearerMeasurement) {
  SeenDepth s = seen_everywhere(2.3f);
  EXPECT_TRUE(s.sees({2.3, 0.1, 0.1}, 0.02, 1.425e-3));    // on the measured surface
  EXPECT_TRUE(s.sees({1.0, 0.1, 0.1}, 0.02, 1.425e-3));    // in front of it
  EXPECT_TRUE(s.sees({2.32, 0.1, 0.1}, 0.02, 1.425e-3));   // behind it within the margin
  EXPECT_FALSE(s.sees({2.4, 0.1, 0.1}, 0.02, 1.425e-3));   // hidden behind it
  EXPECT_FALSE(s.sees({-1.0, 0.1, 0.1}, 0.02, 1.425e-3));  // behind the camera
  EXPECT_FALSE(s.sees({1.0, 5.0, 0.0}, 0.02, 1.425e-3));   // outside the image
  const Eigen::Vector3d p(1.0, 0.0, 0.0);
  s.z[static_cast<std::size_t>(24) * 64 + 32] = 0.0f;  // a dropout next to its projection
  EXPECT_FALSE(s.sees(p, 0.02, 1.425e-3));
  EXPECT_FALSE(SeenDepth{}.sees(p, 0.02, 1.425e-3));
}

// A 20 cm cube of 400 random points 2 m ahead and, with `with_unseen`, 11 unseen points on the
// line x 2.20..2.50 m at y = z = 0.1 m behind its face.
DetectedObstacle cube_with_unseen_line(std::mt19937& rng, bool with_unseen) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  DetectedObstacle ob;
  for (int i = 0; i < 400; ++i)
    ob.cloud.emplace_back(2.0 + 0.2 * u(rng), 0.2 * u(rng), 0.2 * u(rng));
  if (with_unseen) {
    for (int i = 0; i <= 10; ++i) ob.unseen.emplace_back(2.2 + 0.03 * i, 0.1, 0.1);
  }
  ob.points = static_cast<int>(ob.cloud.size());
  std::vector<geometry::Ssv> pts;
  for (const auto& p : ob.cloud) pts.push_back(geometry::Ssv::point(p, 0.0));
  ob.box = geometry::gravity_aligned_box(pts);
  ob.ssvs = {geometry::Ssv::point({2.1, 0.1, 0.1}, 0.5)};
  return ob;
}

// Unseen points go into the SSVs, not the box; with carve_unseen they stay until a view sees
// past them (space carving): a view that does not show them keeps them.
TEST(ObstacleTracker, UnseenPointsStayInTheSsvsNotTheBoxUntilAViewSeesPastThem) {
  std::mt19937 rng(5);
  auto detection = [&](bool with_unseen) { return cube_with_unseen_line(rng, with_unseen); };
  TrackerOptions carving;
  carving.carve_unseen = true;
  ObstacleTracker tracker(carving);
  FrameObstacles f;
  for (int k = 0; k < 2; ++k) {
    f.timestamp = 0.1 * k;
    f.obstacles = {detection(true)};
    tracker.update(f);
  }
  ASSERT_EQ(tracker.environment().size(), 1u);
  auto t = tracker.environment()[0];
  EXPECT_LT(t.box.center.x() + 0.5 * std::max(t.box.size.x(), t.box.size.y()), 2.25);
  for (const auto& p : t.unseen) {
    double d = 1e9;
    for (const auto& s : t.ssvs)
      d = std::min(d, geometry::distance(geometry::Ssv::point(p, 0), s).distance);
    EXPECT_LE(d, 1e-9);
  }
  EXPECT_EQ(t.unseen.size(), 11u);
  f.timestamp = 0.2;
  f.obstacles = {detection(false)};
  tracker.update(f);
  ASSERT_EQ(tracker.environment().size(), 1u);
  EXPECT_EQ(tracker.environment()[0].unseen.size(), 11u) << "no view saw past them yet";
  // A view that measured 2.3 m along the unseen points' line sees past those nearer than
  // 2.3 m less the margin (2.26 cm): x 2.20, 2.23 and 2.26 of 2.20..2.50.
  f.timestamp = 0.3;
  f.seen = seen_everywhere(2.3f);
  tracker.update(f);
  const auto after = tracker.environment()[0];
  EXPECT_EQ(after.unseen.size(), 8u);
  for (const auto& p : after.unseen) EXPECT_GT(p.x(), 2.27);
  // Out of sight (not detected in the frame) they are carved too, and the model refitted.
  f.timestamp = 0.4;
  f.obstacles.clear();
  f.floor.found = true;
  f.seen = seen_everywhere(3.0f);
  const EnvironmentUpdate up = tracker.update(f);
  ASSERT_EQ(tracker.environment().size(), 1u);
  EXPECT_TRUE(tracker.environment()[0].unseen.empty());
  EXPECT_EQ(up.changed.size(), 1u);

  // The newest view's only (carve_unseen off, the default): a view without unseen points
  // empties them.
  ObstacleTracker plain;
  FrameObstacles g;
  for (int k = 0; k < 2; ++k) {
    g.timestamp = 0.1 * k;
    g.obstacles = {detection(true)};
    plain.update(g);
  }
  g.timestamp = 0.2;
  g.obstacles = {detection(false)};
  plain.update(g);
  EXPECT_TRUE(plain.environment()[0].unseen.empty());
}

// A static track's newest unseen points are carved by the recent views since it was first
// seen (TrackerOptions::carve_views): what one view could not see, an earlier one may have seen
// past. A view from before the track began does not count, nor with carve_views 0.
TEST(ObstacleTracker, NewUnseenPointsAreCarvedByTheRecentViewsSinceTheTrackBegan) {
  std::mt19937 rng(6);
  auto detection = [&] { return cube_with_unseen_line(rng, true); };
  // Frames 0 and 0.1 have no pose (no depths to carve with); 0.2 measured 2.3 m along the
  // unseen points' line; 0.3 has no pose again but its unseen points are carved by 0.2's.
  auto run = [&](const TrackerOptions& options, bool seen_before_track) {
    ObstacleTracker tracker(options);
    FrameObstacles f;
    if (seen_before_track) {
      f.timestamp = -0.1;
      f.seen = seen_everywhere(2.3f);
      tracker.update(f);
      f.seen = SeenDepth{};
    }
    std::vector<std::size_t> unseen;
    for (int k = 0; k < 4; ++k) {
      f.timestamp = 0.1 * k;
      f.seen = k == 2 && !seen_before_track ? seen_everywhere(2.3f) : SeenDepth{};
      f.obstacles = {detection()};
      tracker.update(f);
      unseen.push_back(tracker.tracks().at(0).unseen.size());
    }
    return unseen;
  };
  TrackerOptions defaults;
  defaults.carve_views = 30;
  defaults.carve_fused = false;  // the fused surface's carving has its own test
  // 2.20, 2.23 and 2.26 lie nearer than 2.3 m less the margin (2.26 cm): carved by 0.2's view
  // in its own frame and in the next, which cannot see past them itself.
  EXPECT_EQ(run(defaults, false), (std::vector<std::size_t>{11, 11, 8, 8}));
  TrackerOptions no_history = defaults;
  no_history.carve_views = 0;
  EXPECT_EQ(run(no_history, false), (std::vector<std::size_t>{11, 11, 11, 11}));
  EXPECT_EQ(run(defaults, true), (std::vector<std::size_t>{11, 11, 11, 11}))
      << "a view from before the track began says nothing of it";
  // Nor a view from before it last moved (here: a detection without a cloud, which restarts a
  // track as moving does): frame 0.4 keeps all of its unseen points.
  {
    ObstacleTracker tracker(defaults);
    FrameObstacles f;
    for (int k = 0; k < 5; ++k) {
      f.timestamp = 0.1 * k;
      f.seen = k == 2 ? seen_everywhere(2.3f) : SeenDepth{};
      f.obstacles = {detection()};
      if (k == 3) f.obstacles[0].cloud.clear();
      tracker.update(f);
    }
    EXPECT_EQ(tracker.tracks().at(0).unseen.size(), 11u);
    EXPECT_DOUBLE_EQ(tracker.tracks().at(0).static_since, 0.3);
  }
  TrackerOptions bad;
  bad.carve_views = -1;
  EXPECT_THROW(ObstacleTracker{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace hurdle::perception
