#pragma once

/// @file
/// Synthetic datasets: a scene rendered along a camera path, with a sensor model, written in
/// the TUM layout with the scene as ground truth.

#include <filesystem>
#include <functional>
#include <string>

#include "datasets/frame.hpp"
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

}  // namespace hurdle::datasets
