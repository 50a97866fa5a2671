#include "datasets/synth.hpp"

#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>

#include "datasets/embree_scene.hpp"
#include "datasets/io.hpp"
#include "datasets/scene.hpp"

namespace hurdle::datasets {

void SynthOptions::validate() const {
  if (out.empty()) throw std::invalid_argument("synth: --out must name a folder");
  if (frames < 1 || frames > 100000) {
    throw std::invalid_argument("synth: --frames must be in [1, 100000], got " +
                                std::to_string(frames));
  }
  if (!std::isfinite(rate_hz) || rate_hz <= 0.0 || rate_hz > 1000.0) {
    throw std::invalid_argument("synth: --rate must be in (0, 1000] Hz, got " +
                                std::to_string(rate_hz));
  }
  intrinsics.validate();
}

SynthSummary synthesize(const SynthOptions& options,
                        const std::function<void(int, int)>& progress) {
  options.validate();
  return synthesize(load_scene(options.scene), options, progress);
}

SynthSummary synthesize(const Scene& scene, const SynthOptions& options,
                        const std::function<void(int, int)>& progress) {
  options.validate();
  bool moving = false;
  for (const auto& o : scene.obstacles) moving = moving || !o.v_W.isZero();
  const SensorModel sensor = options.noise ? SensorModel::kinect() : SensorModel::off();
  std::mt19937 rng(options.seed);

  TumWriter writer(options.out, options.intrinsics);
  SynthSummary summary;
  summary.scene_name = scene.name;
  summary.obstacles = static_cast<int>(scene.obstacles.size());
  std::unique_ptr<EmbreeScene> embree;
  std::vector<float> incidence;
  for (int i = 0; i < options.frames; ++i) {
    const double t = i / options.rate_hz;
    // A static scene is built once; moving obstacles need the scene at each frame's time.
    if (!embree || moving) embree = std::make_unique<EmbreeScene>(scene, t);
    Frame f;
    f.timestamp = t;
    f.intrinsics = options.intrinsics;
    f.X_WC = options.path.pose_at(t);
    f.depth =
        embree->render(options.intrinsics, *f.X_WC, nullptr, sensor.grazing ? &incidence : nullptr);
    sensor.apply(f.depth, incidence, options.intrinsics, rng);
    summary.valid_pixels += f.depth.valid_count();
    writer.add(f);
    ++summary.frames;
    if (progress) progress(i + 1, options.frames);
  }
  writer.finish(scene_to_json(scene));
  return summary;
}

const char* to_string(Adversarial kind) {
  switch (kind) {
    case Adversarial::kNoise:
      return "noise";
    case Adversarial::kWall:
      return "wall_0_4m";
    case Adversarial::kTinyClusters:
      return "tiny_clusters";
    case Adversarial::kOneCluster:
      return "one_cluster";
    case Adversarial::kFlyingPixels:
      return "flying_pixels";
    case Adversarial::kEmpty:
      return "empty";
    case Adversarial::kNonFinite:
      return "non_finite";
  }
  return "?";
}

std::vector<Adversarial> all_adversarial() {
  return {Adversarial::kNoise,        Adversarial::kWall,  Adversarial::kTinyClusters,
          Adversarial::kOneCluster,   Adversarial::kFlyingPixels, Adversarial::kEmpty,
          Adversarial::kNonFinite};
}

Frame adversarial_frame(Adversarial kind, unsigned seed) {
  Frame frame;
  frame.X_WC = CameraPath{Eigen::Vector3d(-0.6, 0, 1.75)}.pose_at(0.0);
  const EmbreeScene flat(builtin_scene("flat"));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  auto& d = frame.depth;
  const int w = frame.intrinsics.width, h = frame.intrinsics.height;
  switch (kind) {
    case Adversarial::kNoise:  // every pixel a random depth
      d = DepthImage(w, h);
      for (float& z : d.depth_m) z = 0.3f + 7.7f * u(rng);
      break;
    case Adversarial::kWall:  // a wall 0.4 m in front of the camera fills the view
      d = DepthImage(w, h);
      for (float& z : d.depth_m) z = 0.4f;
      break;
    case Adversarial::kTinyClusters: {  // the floor with thousands of 3 x 3 pixel spikes
      d = flat.render(frame.intrinsics, *frame.X_WC);
      for (int v = 1; v + 1 < h; v += 6) {
        for (int u0 = 1; u0 + 1 < w; u0 += 6) {
          const float z = d.at(u0, v) * 0.9f;
          for (int dv = -1; dv <= 1; ++dv)
            for (int du = -1; du <= 1; ++du) d.at(u0 + du, v + dv) = z;
        }
      }
      break;
    }
    case Adversarial::kOneCluster:  // one surface of every pixel, a slope rising from the floor
      d = DepthImage(w, h);
      for (int v = 0; v < h; ++v)
        for (int u0 = 0; u0 < w; ++u0) d.at(u0, v) = 1.0f + 0.002f * v;
      break;
    case Adversarial::kFlyingPixels:  // the floor, a third of its pixels flying at random depths
      d = flat.render(frame.intrinsics, *frame.X_WC);
      for (float& z : d.depth_m) {
        if (u(rng) < 0.33f) z = 0.3f + 7.7f * u(rng);
      }
      break;
    case Adversarial::kEmpty:
      d = DepthImage(w, h);
      break;
    case Adversarial::kNonFinite: {  // NaN, inf, negative and huge depths over the floor
      d = flat.render(frame.intrinsics, *frame.X_WC);
      const float bad[] = {std::numeric_limits<float>::quiet_NaN(),
                           std::numeric_limits<float>::infinity(), -1.0f, 1e30f};
      for (std::size_t i = 0; i < d.depth_m.size(); ++i) {
        if (i % 3 == 0) d.depth_m[i] = bad[(i / 3) % 4];
      }
      break;
    }
  }
  return frame;
}

}  // namespace hurdle::datasets
