// Detection and fitting accuracy against Embree ground truth on 200 seeded random obstacles
// (boxes, prisms, cylinders; random sizes and yaw), ours against the TUM PCA heuristic on the
// same points. Prints one table.

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "datasets/embree_scene.hpp"
#include "datasets/scene.hpp"
#include "datasets/sensor_model.hpp"
#include "geometry/distance.hpp"
#include "perception/obstacle_detector.hpp"
#include "perception/obstacle_fit.hpp"
#include "perception/tum_baseline.hpp"

namespace hurdle::perception {
namespace {

using Eigen::Vector3d;

double enclosed(const std::vector<Vector3d>& samples, const std::vector<geometry::Ssv>& ssvs) {
  int in = 0;
  for (const auto& p : samples) {
    for (const auto& s : ssvs) {
      if (geometry::distance(geometry::Ssv::point(p, 0.0), s).distance <= 1e-9) {
        ++in;
        break;
      }
    }
  }
  return samples.empty() ? 1.0 : static_cast<double>(in) / static_cast<double>(samples.size());
}

double volume_of(const std::vector<geometry::Ssv>& ssvs) {
  double v = 0.0;
  for (const auto& s : ssvs) v += ssv_volume(s);
  return v;
}

// Enclosure of the visible surface by one method's SSVs on one obstacle, summed over the study.
struct Enclosure {
  double sum = 0.0, worst = 1.0;
  int full = 0;
  void add(double f) {
    sum += f;
    worst = std::min(worst, f);
    full += f == 1.0;
  }
};

struct MethodStats {
  Enclosure visible;       // every unoccluded surface sample in the image
  Enclosure observable;    // of those, the ones on faces seen obliquely enough to be measured
  double tightness = 0.0;  // sum of SSV volume / true volume
};

struct Study {
  int truths = 0, found = 0, detections = 0, matched = 0, split = 0, fitted = 0, tighter = 0;
  int sets = 0;   // obstacles our fit gave a set of SSVs
  int slabs = 0;  // obstacles our fit gave a slab
  MethodStats ours, tum;
  MethodStats tum_measured;  // the heuristic on the measured points only, as TUM's system had
  double height_error = 0.0, height_error_abs = 0.0;  // box top - true height, summed
  double fraction(const Enclosure& e) const { return e.sum / fitted; }
};

// The visible samples whose face the camera sees within `max_incidence_deg` of its normal, what
// a depth sensor can measure: the Kinect model, like a Kinect, returns nothing beyond 75
// degrees, and even a noise-free render gives a face seen nearly edge-on a sliver of pixels or
// none (case 1 of the study: a prism's end face at 89.8 degrees, 52 % of its visible samples).
std::vector<Vector3d> observable(const std::vector<Vector3d>& visible,
                                 const geometry::TriangleMesh& mesh_W, const Vector3d& camera,
                                 double max_incidence_deg) {
  std::vector<Vector3d> out;
  const double min_cos = std::cos(max_incidence_deg * M_PI / 180.0);
  for (const auto& p : visible) {
    double nearest = std::numeric_limits<double>::infinity();
    Vector3d normal = Vector3d::UnitZ();
    for (const auto& t : mesh_W.triangles) {
      const Vector3d &a = mesh_W.vertices[static_cast<std::size_t>(t[0])],
                     &b = mesh_W.vertices[static_cast<std::size_t>(t[1])],
                     &c = mesh_W.vertices[static_cast<std::size_t>(t[2])];
      const double d =
          geometry::distance(geometry::Ssv::point(p, 0.0), geometry::Ssv::triangle(a, b, c, 0.0))
              .distance;
      if (d < nearest) {
        nearest = d;
        normal = (b - a).cross(c - a).normalized();
      }
    }
    if (normal.dot((camera - p).normalized()) >= min_cos) out.push_back(p);
  }
  return out;
}

// 200 seeded random boxes, prisms and cylinders (the first 40 under the sanitizers, which look
// for memory errors, not for statistics), one per frame of the head camera, noise off or the
// Kinect sensor model; ours against the TUM heuristic on the same points and margin.
#if defined(HURDLE_SANITIZED)
constexpr int kStudyObstacles = 40;
#else
constexpr int kStudyObstacles = 200;
#endif

Study run_study(bool noise, bool shadows = false) {
  const double max_incidence_deg = noise ? 75.0 : 85.0;
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const datasets::CameraPath path;  // the head camera at 1.75 m, 33 degrees down
  const Eigen::Isometry3d X_WC = path.pose_at(0.0);
  DetectorOptions dopt;
  dopt.keep_clouds = true;
  dopt.shadow_side_contours = shadows;
  // Exact renders have no mixed pixels, and there the filter would drop faces seen beyond about
  // 80 degrees, whose depth steps from pixel to pixel like a blend's: it is for sensors.
  if (!noise) dopt.mixed_pixel_jump = 0.0;
  ObstacleDetector detector(dopt);
  Study st;
  for (int k = 0; k < kStudyObstacles; ++k) {
    const int kind = k % 3;
    const Vector3d size(0.05 + 0.5 * u(rng), 0.05 + 0.5 * u(rng), 0.05 + 0.5 * u(rng));
    datasets::Scene scene;
    datasets::SceneObstacle o;
    o.id = 1;
    o.shape.kind = kind == 0   ? datasets::ShapeKind::kBox
                   : kind == 1 ? datasets::ShapeKind::kPrism
                               : datasets::ShapeKind::kCylinder;
    o.shape.size = kind == 2 ? Vector3d(size.x() / 2, size.x() / 2, size.z()) : size;
    o.shape.mesh_O = datasets::shape_mesh(o.shape.kind, o.shape.size);
    o.X_WO.linear() = Eigen::AngleAxisd(u(rng) * 2 * M_PI, Vector3d::UnitZ()).toRotationMatrix();
    o.X_WO.translation() = Vector3d(1.4 + 1.2 * u(rng), -0.4 + 0.8 * u(rng), 0.0);
    scene.obstacles.push_back(o);
    const double true_volume = o.shape.mesh_O.volume();
    const datasets::EmbreeScene es(scene);
    datasets::Frame f;
    f.X_WC = X_WC;
    std::vector<float> incidence;
    f.depth = es.render(f.intrinsics, X_WC, nullptr, &incidence);
    if (noise) {
      std::mt19937 noise_rng(1000 + static_cast<unsigned>(k));
      datasets::SensorModel::kinect().apply(f.depth, incidence, f.intrinsics, noise_rng);
    }
    const FrameObstacles r = detector.detect(f);
    ++st.truths;
    st.detections += static_cast<int>(r.obstacles.size());
    // Every detection near the truth belongs to it (a split obstacle gives several).
    std::vector<geometry::Ssv> ours;
    std::vector<geometry::Ssv> theirs, theirs_measured;
    int parts = 0;
    double top = 0.0, our_volume = 0.0;
    for (const auto& ob : r.obstacles) {
      if ((ob.box.center - o.X_WO.translation()).head<2>().norm() >= 0.3) continue;
      ++st.matched;
      ++parts;
      top = std::max(top, ob.box.top());
      const bool slab = std::string(ob.kind) == "slab";
      st.slabs += slab;
      st.sets += ob.ssvs.size() > 1 && !slab;
      ours.insert(ours.end(), ob.ssvs.begin(), ob.ssvs.end());
      our_volume += ob.volume;  // a slab: its union's; a set: the sum of its members' volumes
      // The baseline: the same recipe (points, feet, strip, margin) with the heuristic's fit,
      // once with the unseen points as ours gets them and once on what was measured only.
      FitOptions tum_options = dopt.fit_options();
      tum_options.method = FitMethod::kTumHeuristic;
      ObstaclePoints in;
      in.measured = ob.cloud;
      in.strip = ob.strip;
      in.unseen = ob.unseen;
      in.range = ob.range;
      const ObstacleFit tum = fit_obstacle(in, r.floor, tum_options);
      theirs.insert(theirs.end(), tum.ssvs.begin(), tum.ssvs.end());
      tum_options.include_unseen = false;
      const ObstacleFit measured = fit_obstacle(in, r.floor, tum_options);
      theirs_measured.insert(theirs_measured.end(), measured.ssvs.begin(), measured.ssvs.end());
    }
    if (parts == 0) continue;
    ++st.found;
    st.split += parts > 1;
    const auto visible =
        es.visible(es.surface_samples(1, 20000, static_cast<unsigned>(k)), f.intrinsics, X_WC);
    const auto seen = observable(visible, o.mesh_W(0.0), X_WC.translation(), max_incidence_deg);
    const double eo = enclosed(visible, ours), et = enclosed(visible, theirs);
    const double so = enclosed(seen, ours), sn = enclosed(seen, theirs);
    st.ours.visible.add(eo);
    st.tum.visible.add(et);
    st.ours.observable.add(so);
    st.tum.observable.add(sn);
    st.tum_measured.visible.add(enclosed(visible, theirs_measured));
    st.tum_measured.observable.add(enclosed(seen, theirs_measured));
    if (so < 1.0 || eo < 0.99) {
      std::printf(
          "  case %d: %s %.3f x %.3f x %.3f at (%.2f, %.2f): enclosed of %zu visible samples "
          "hurdle %.4f, TUM %.4f; of %zu observable hurdle %.4f, TUM %.4f\n",
          k, datasets::to_string(o.shape.kind), o.shape.size.x(), o.shape.size.y(),
          o.shape.size.z(), o.X_WO.translation().x(), o.X_WO.translation().y(), visible.size(), eo,
          et, seen.size(), so, sn);
    }
    const double to = our_volume / true_volume, tt = volume_of(theirs) / true_volume;
    st.ours.tightness += to;
    st.tum.tightness += tt;
    st.tum_measured.tightness += volume_of(theirs_measured) / true_volume;
    st.tighter += to < tt;
    st.height_error += top - o.shape.size.z();
    st.height_error_abs += std::abs(top - o.shape.size.z());
    ++st.fitted;
  }
  const double recall = static_cast<double>(st.found) / st.truths;
  const double precision = st.detections ? static_cast<double>(st.matched) / st.detections : 0.0;
  std::printf(
      "\n  %d random obstacles (boxes, prisms, cylinders, 5-55 cm, random yaw), %s, head "
      "camera%s\n",
      st.truths, noise ? "Kinect sensor model" : "noise off",
      shadows ? ", side-contour shadows on" : "");
  std::printf("  detection: recall %.3f, precision %.3f, %d obstacles split into several\n", recall,
              precision, st.split);
  std::printf("  %-14s %-27s observable (<= %2.0f deg)      %s\n", "", "visible samples enclosed",
              max_incidence_deg, "SSV volume /");
  std::printf("  %-14s %-9s %-8s %-8s  %-9s %-8s %-8s  %s\n", "method", "mean", "worst", "full",
              "mean", "worst", "full", "true volume");
  for (const auto& [name, m] :
       {std::pair<const char*, const MethodStats&>{"hurdle", st.ours},
        std::pair<const char*, const MethodStats&>{"TUM heuristic", st.tum},
        std::pair<const char*, const MethodStats&>{"TUM, measured", st.tum_measured}}) {
    std::printf("  %-14s %-9.5f %-8.4f %3d/%-4d  %-9.5f %-8.4f %3d/%-4d  %.2f\n", name,
                st.fraction(m.visible), m.visible.worst, m.visible.full, st.fitted,
                st.fraction(m.observable), m.observable.worst, m.observable.full, st.fitted,
                m.tightness / st.fitted);
  }
  std::printf(
      "  (TUM heuristic: on the same points as hurdle; TUM, measured: on the measured points "
      "only,\n"
      "  without the unseen ones that hurdle adds for dropouts%s)\n"
      "  hurdle tighter on %d of %d, a slab on %d, a set of SSVs on %d; box height - true height: "
      "mean %+.4f m, |mean| %.4f m\n",
      shadows ? " and side-contour shadows" : "", st.tighter, st.fitted, st.slabs, st.sets,
      st.height_error / st.fitted, st.height_error_abs / st.fitted);
  return st;
}

TEST(Accuracy, NoiseOffOursAgainstTheTumHeuristicOn200RandomObstacles) {
  const Study st = run_study(false);
  ASSERT_GT(st.fitted, 3 * kStudyObstacles / 4);
  EXPECT_GE(static_cast<double>(st.found) / st.truths, 0.95);
  EXPECT_GE(static_cast<double>(st.matched) / st.detections, 0.95);
  // 100 % of the surface inside with noise off, and enclosing at least as well as the
  // heuristic while tighter.
  EXPECT_EQ(st.ours.observable.full, st.fitted);
  EXPECT_GE(st.ours.visible.sum, st.tum.visible.sum);
  EXPECT_GE(st.ours.observable.sum, st.tum.observable.sum);
  EXPECT_LT(st.ours.tightness, st.tum.tightness);
}

TEST(Accuracy, KinectNoiseOursAgainstTheTumHeuristicOn200RandomObstacles) {
  const Study st = run_study(true);
  ASSERT_GT(st.fitted, 3 * kStudyObstacles / 4);
  EXPECT_GE(static_cast<double>(st.found) / st.truths, 0.95);
  EXPECT_GE(static_cast<double>(st.matched) / st.detections, 0.95);
  // At least 99.9 % of the visible surface inside with the sensor model on, over the 200
  // obstacles (the 40 of the sanitizer build give 99.73 %: one obstacle weighs five times more).
  // The sensor drops faces seen beyond 75 degrees; the dropout fill keeps them inside.
  EXPECT_GE(st.fraction(st.ours.visible), kStudyObstacles == 200 ? 0.999 : 0.995);
  // Enclosing at least as well as the heuristic on the same points: both enclose every point,
  // so they differ only between points, here by a few visible samples out of thousands per
  // obstacle (1e-3 of a sum of 200 fractions is 5e-6 of the mean).
  EXPECT_GE(st.ours.visible.sum, st.tum.visible.sum - 1e-3);
  EXPECT_GE(st.ours.visible.full, st.tum.visible.full);
  EXPECT_GE(st.ours.observable.sum, st.tum.observable.sum);
  EXPECT_LT(st.ours.tightness, st.tum.tightness);
  // Without the fill, as TUM's system had it, the dropped faces fall outside.
  EXPECT_LT(st.fraction(st.tum_measured.visible), 0.99);
}

TEST(Accuracy, NoiseOffWithSideContourShadowsEveryVisibleSampleIsInside) {
  // Faces seen at 85-90 degrees give a fraction of a pixel or none; the side-contour shadows
  // (off by default: about three times the volume) enclose them too.
  const Study st = run_study(false, true);
  ASSERT_GT(st.fitted, 3 * kStudyObstacles / 4);
  EXPECT_EQ(st.ours.visible.full, st.fitted);
  EXPECT_GE(st.ours.visible.sum, st.tum.visible.sum);
  EXPECT_LT(st.ours.tightness, st.tum.tightness);
}

TEST(TumBaseline, PicksByEigenvalueRatiosAndEncloses) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vector3d> rod, ball, slab;
  for (int i = 0; i < 300; ++i) {
    rod.emplace_back(u(rng), 0.05 * u(rng), 0.05 * u(rng));
    ball.emplace_back(u(rng), u(rng), u(rng));
    slab.emplace_back(u(rng), 0.6 * u(rng), 0.01 * u(rng));
  }
  EXPECT_STREQ(fit_tum_heuristic(rod, 0.0).kind, "line");
  EXPECT_STREQ(fit_tum_heuristic(ball, 0.0).kind, "point");
  EXPECT_STREQ(fit_tum_heuristic(slab, 0.0).kind, "two points");
  for (const auto* set : {&rod, &ball, &slab}) {
    const auto c = fit_tum_heuristic(*set, 0.01);
    EXPECT_EQ(enclosed(*set, c.ssvs), 1.0);
  }
  EXPECT_THROW(fit_tum_heuristic(std::vector<Vector3d>{}, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace hurdle::perception
