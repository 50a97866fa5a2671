#include "datasets/synth.hpp"

#include <cmath>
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
  const Scene scene = load_scene(options.scene);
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

}  // namespace hurdle::datasets
