#pragma once

/// @file
/// A seeded model of a structured-light depth camera (Kinect / Xtion class) applied to exact
/// renders, and the default head-camera path.

#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "datasets/frame.hpp"

namespace hurdle::datasets {

/// Each effect can be switched off; with all off, apply() leaves the image unchanged.
struct SensorModel {
  /// Depth noise, sigma = sigma_per_z2 * z^2 (Khoshelham and Elberink 2012: 1.425e-3 / m).
  bool depth_noise = true;
  double sigma_per_z2 = 1.425e-3;  ///< [1/m]
  /// Disparity quantisation: d = fx * baseline / z rounded to 1/subpixel_steps px.
  bool quantisation = true;
  double baseline = 0.075;  ///< [m] projector-camera baseline
  int subpixel_steps = 8;   ///< disparity resolution 1/8 px
  /// Range limit: depths outside [min_range, max_range] are missing.
  bool range_limit = true;
  double min_range = 0.5;  ///< [m]
  double max_range = 4.5;  ///< [m]
  /// Grazing angles: missing where the ray meets the surface at more than this from its normal.
  bool grazing = true;
  double max_incidence_deg = 75.0;
  /// Mixed ("flying") pixels: at a depth jump of more than flying_jump * z between 4-neighbours,
  /// the nearer pixel takes a depth between both with probability flying_probability.
  bool flying_pixels = true;
  double flying_jump = 0.05;
  double flying_probability = 0.5;

  /// Every effect on, Kinect figures.
  static SensorModel kinect() { return {}; }
  /// Every effect off: the render stays exact.
  static SensorModel off();

  /// Throws std::invalid_argument naming the bad field.
  void validate() const;

  /// Applies the enabled effects in the order of a real sensor (flying pixels, quantisation,
  /// noise, range and grazing dropout). `cos_incidence` as from EmbreeScene::render() (may be
  /// empty when grazing is off). The result holds only finite depths and zeros.
  void apply(DepthImage& depth, const std::vector<float>& cos_incidence, const Intrinsics& K,
             std::mt19937& rng) const;
};

/// A head camera moving along the walking direction (W's x): at `height` above the floor,
/// pitched `pitch` down, starting at `start`, at `speed`. Defaults: Lola's head
/// camera, about 1.75 m high and 33 degrees down, walking at 0.35 m/s.
struct CameraPath {
  Eigen::Vector3d start = Eigen::Vector3d(0.0, 0.0, 1.75);  ///< [m], z is the height
  double pitch = 33.0 * 3.14159265358979323846 / 180.0;     ///< [rad] down from horizontal
  double speed = 0.35;                                      ///< [m/s] along W's x
  /// X_WC at time t [s].
  Eigen::Isometry3d pose_at(double t) const;
};

}  // namespace hurdle::datasets
