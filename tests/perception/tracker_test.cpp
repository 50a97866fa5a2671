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
  ObstacleTracker tracker(topt), plain(forgetful);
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
  EXPECT_TRUE(has_box(final_env));             // ...and is still there, near the feet,
  EXPECT_FALSE(has_box(plain.environment()));  // which a tracker that keeps nothing drops
  for (const auto& t : final_env) {
    EXPECT_GT(t.hits, 5);
    if (std::abs(t.box.center.x() - 1.2) < 0.1) {
      EXPECT_NEAR(t.box.top(), 0.161, 0.03);  // Kinect noise and flying pixels add up to ~2 cm
    }
  }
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
  EXPECT_NEAR(env[0].velocity.y(), -0.4, 0.1);
  EXPECT_NEAR(env[0].velocity.x(), 0.0, 0.1);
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
TEST(ObstacleTracker, UnseenPointsOfTheNewestViewInTheSsvsNotTheBox) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto detection = [&](bool with_unseen) {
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
  };
  ObstacleTracker tracker;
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
  EXPECT_TRUE(tracker.environment()[0].unseen.empty());
}

}  // namespace
}  // namespace hurdle::perception
