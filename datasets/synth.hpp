#pragma once

/// @file
/// Synthetic datasets: a scene rendered along a camera path, with a sensor model, written in
/// the TUM layout with the scene as ground truth.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "datasets/frame.hpp"
#include "datasets/scene.hpp"
#include "datasets/sensor_model.hpp"

namespace hurdle::datasets {

struct SynthOptions {
  std::string scene = "exp1";  ///< a built-in scene name or a scene file
  std::filesystem::path out;   ///< the dataset folder to write
  int frames = 90;
  double rate_hz = 30.0;
  bool noise = false;  ///< false: exact renders; true: SensorModel::kinect()
  unsigned seed = 1;
  Intrinsics intrinsics;  ///< default: 640x480, 525 px
  CameraPath path;
  /// Throws std::invalid_argument naming the bad option.
  void validate() const;
};

struct SynthSummary {
  int frames = 0;
  std::size_t valid_pixels = 0;  ///< over all frames
  int obstacles = 0;
  std::string scene_name;
};

/// Renders and writes the dataset; `progress(done, total)` is called after each frame.
SynthSummary synthesize(const SynthOptions& options,
                        const std::function<void(int, int)>& progress = {});

/// The same for a scene already loaded (options.scene is not read).
SynthSummary synthesize(const Scene& scene, const SynthOptions& options,
                        const std::function<void(int, int)>& progress = {});

/// Frames built to be hard for perception (a 30 Hz camera needs its worst case, not its median),
/// 640x480 from the head camera's pose 0.6 m behind the origin at 1.75 m over the floor:
/// kNoise every pixel a random depth in 0.3-8 m; kWall a wall 0.4 m in front filling the view;
/// kTinyClusters the floor with thousands of 3x3-pixel spikes; kOneCluster one surface of every
/// pixel; kFlyingPixels the floor with a third of its pixels at random depths; kEmpty no valid
/// pixel; kNonFinite the floor with every third pixel NaN, inf, negative or 1e30.
enum class Adversarial { kNoise, kWall, kTinyClusters, kOneCluster, kFlyingPixels, kEmpty, kNonFinite };
const char* to_string(Adversarial kind);
std::vector<Adversarial> all_adversarial();
/// The frame, seeded (same seed, same frame).
Frame adversarial_frame(Adversarial kind, unsigned seed = 7);

}  // namespace hurdle::datasets
