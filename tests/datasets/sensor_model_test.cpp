#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "datasets/embree_scene.hpp"
#include "datasets/io.hpp"
#include "datasets/scene.hpp"
#include "datasets/sensor_model.hpp"
#include "datasets/synth.hpp"

namespace hurdle::datasets {
namespace {

namespace fs = std::filesystem;

// A wall facing the camera at distance z: every pixel sees it head-on.
DepthImage wall(double z, int w = 200, int h = 200) {
  DepthImage d(w, h);
  for (float& p : d.depth_m) p = static_cast<float>(z);
  return d;
}

TEST(SensorModel, OffLeavesTheRenderExact) {
  const EmbreeScene es(builtin_scene("course"));
  Intrinsics K;
  std::vector<float> inc;
  const DepthImage exact = es.render(K, CameraPath{}.pose_at(0.5), nullptr, &inc);
  DepthImage d = exact;
  std::mt19937 rng(1);
  SensorModel::off().apply(d, inc, K, rng);
  EXPECT_EQ(d.depth_m, exact.depth_m);
}

TEST(SensorModel, NoiseGrowsWithDepthSquared) {
  SensorModel m = SensorModel::off();
  m.depth_noise = true;
  Intrinsics K;
  std::mt19937 rng(2);
  double sigma[2];
  const double z[2] = {1.0, 3.0};
  for (int k = 0; k < 2; ++k) {
    DepthImage d = wall(z[k]);
    m.apply(d, {}, K, rng);
    double sum = 0, sum2 = 0;
    for (float p : d.depth_m) {
      sum += p - z[k];
      sum2 += (p - z[k]) * (p - z[k]);
    }
    const double n = static_cast<double>(d.depth_m.size());
    sigma[k] = std::sqrt(sum2 / n - (sum / n) * (sum / n));
    EXPECT_NEAR(sigma[k], m.sigma_per_z2 * z[k] * z[k], 0.03 * m.sigma_per_z2 * z[k] * z[k]);
    EXPECT_NEAR(sum / n, 0.0, 3 * sigma[k] / std::sqrt(n));
  }
  EXPECT_NEAR(sigma[1] / sigma[0], 9.0, 0.5);
}

TEST(SensorModel, QuantisationRangeAndGrazing) {
  Intrinsics K;
  std::mt19937 rng(3);
  SensorModel q = SensorModel::off();
  q.quantisation = true;
  DepthImage d = wall(2.0031);
  q.apply(d, {}, K, rng);
  const double fb = K.fx * q.baseline;
  const double disparity = fb / d.depth_m[0];
  EXPECT_NEAR(disparity * 8, std::round(disparity * 8), 1e-3);  // on the 1/8 px grid
  EXPECT_LE(std::abs(d.depth_m[0] - 2.0031), 2.0031 * 2.0031 / fb / 16 + 1e-6);  // half a step

  SensorModel r = SensorModel::off();
  r.range_limit = true;
  DepthImage near = wall(0.3), far = wall(5.0), ok = wall(2.0);
  r.apply(near, {}, K, rng);
  r.apply(far, {}, K, rng);
  r.apply(ok, {}, K, rng);
  EXPECT_EQ(near.valid_count(), 0u);
  EXPECT_EQ(far.valid_count(), 0u);
  EXPECT_EQ(ok.valid_count(), ok.depth_m.size());

  SensorModel g = SensorModel::off();
  g.grazing = true;
  DepthImage two = wall(2.0, 2, 1);
  g.apply(two,
          {static_cast<float>(std::cos(80 * M_PI / 180)),
           static_cast<float>(std::cos(60 * M_PI / 180))},
          K, rng);
  EXPECT_EQ(two.depth_m[0], 0.0f);  // 80 degrees: missing
  EXPECT_EQ(two.depth_m[1], 2.0f);  // 60 degrees: kept
  EXPECT_THROW(g.apply(two, {}, K, rng), std::invalid_argument);
}

TEST(SensorModel, FlyingPixelsAppearOnlyAtDiscontinuities) {
  SensorModel f = SensorModel::off();
  f.flying_pixels = true;
  f.flying_probability = 1.0;
  DepthImage d(100, 10);
  for (int v = 0; v < 10; ++v) {
    for (int u = 0; u < 100; ++u) d.at(u, v) = u < 50 ? 1.0f : 3.0f;
  }
  std::mt19937 rng(4);
  f.apply(d, {}, Intrinsics{}, rng);
  for (int v = 0; v < 10; ++v) {
    for (int u = 0; u < 100; ++u) {
      if (u == 49) {
        EXPECT_GE(d.at(u, v), 1.0f);
        EXPECT_LE(d.at(u, v), 3.0f);
      } else {
        EXPECT_EQ(d.at(u, v), u < 50 ? 1.0f : 3.0f) << u;
      }
    }
  }
}

TEST(SensorModel, SeededAndFinite) {
  const EmbreeScene es(builtin_scene("random:11"));
  Intrinsics K;
  std::vector<float> inc;
  const DepthImage exact = es.render(K, CameraPath{}.pose_at(1.0), nullptr, &inc);
  DepthImage a = exact, b = exact;
  std::mt19937 r1(9), r2(9);
  SensorModel::kinect().apply(a, inc, K, r1);
  SensorModel::kinect().apply(b, inc, K, r2);
  EXPECT_EQ(a.depth_m, b.depth_m);
  for (float z : a.depth_m) ASSERT_TRUE(std::isfinite(z) && z >= 0.0f);
  EXPECT_LT(a.valid_count(), exact.valid_count());
  SensorModel bad;
  bad.flying_probability = 2;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(Synth, WritesADatasetThatReadsBackWithItsGroundTruth) {
  const fs::path dir = fs::temp_directory_path() / "hurdle_synth_test";
  fs::remove_all(dir);
  SynthOptions o;
  o.scene = "exp1";
  o.out = dir;
  o.frames = 4;
  o.rate_hz = 10;
  int calls = 0;
  const SynthSummary s = synthesize(o, [&](int done, int total) {
    EXPECT_EQ(total, 4);
    EXPECT_EQ(done, ++calls);
  });
  EXPECT_EQ(s.frames, 4);
  const Dataset d = read_tum(dir);
  ASSERT_EQ(d.frames.size(), 4u);
  const Scene scene = parse_scene(d.scene_json, "scene.json", dir);
  ASSERT_EQ(scene.obstacles.size(), 1u);
  // The written frames are the renders, to the PNG's 0.2 mm quantisation.
  const EmbreeScene es(scene);
  for (const Frame& f : d.frames) {
    ASSERT_TRUE(f.X_WC);
    EXPECT_LE((f.X_WC->translation() - CameraPath{}.pose_at(f.timestamp).translation()).norm(),
              1e-6);
    const DepthImage r = es.render(f.intrinsics, *f.X_WC);
    double worst = 0;
    for (std::size_t k = 0; k < r.depth_m.size(); ++k) {
      if (r.depth_m[k] > 13.1f) continue;  // beyond the PNG's range
      worst = std::max(worst, static_cast<double>(std::abs(r.depth_m[k] - f.depth.depth_m[k])));
    }
    EXPECT_LE(worst, 0.5 / kTumDepthScale + 1e-6);
  }
  fs::remove_all(dir);
  o.frames = 0;
  EXPECT_THROW(synthesize(o), std::invalid_argument);
}

}  // namespace
}  // namespace hurdle::datasets
