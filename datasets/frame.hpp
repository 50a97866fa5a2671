#pragma once

/// @file
/// The one frame type everything downstream reads: a depth image in metres with its pinhole
/// intrinsics, timestamp and, where known, the camera pose.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace hurdle::datasets {

/// Pinhole intrinsics of a depth camera [pixels]. Pixel (u, v) (u right, v down) sees the ray
/// through ((u - cx) / fx, (v - cy) / fy, 1) in the camera optical frame C.
struct Intrinsics {
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;
  int width = 640;
  int height = 480;

  /// Throws std::invalid_argument naming the bad field (non-finite, non-positive focal length or
  /// size, principal point outside the image).
  void validate() const;
};

/// A z-depth image [m] (distance along the optical axis), row-major; 0 marks an invalid pixel.
struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<float> depth_m;

  DepthImage() = default;
  DepthImage(int w, int h) : width(w), height(h), depth_m(static_cast<std::size_t>(w) * h, 0.0f) {}
  float& at(int u, int v) { return depth_m[static_cast<std::size_t>(v) * width + u]; }
  float at(int u, int v) const { return depth_m[static_cast<std::size_t>(v) * width + u]; }
  bool valid(int u, int v) const { return at(u, v) > 0.0f; }
  /// Number of valid pixels.
  std::size_t valid_count() const;
};

/// One depth frame.
struct Frame {
  double timestamp = 0.0;  ///< [s]
  DepthImage depth;
  Intrinsics intrinsics;
  std::optional<Eigen::Isometry3d> X_WC;  ///< camera pose in W, where known

  /// A pose farther from the origin of W than this [m] is taken for a corrupt one: the
  /// perception's 1 cm cells stay within the range of their integer indices.
  static constexpr double kMaxPoseDistance = 1e4;

  /// Throws std::invalid_argument, the message starting with `who`, if the intrinsics are
  /// invalid, the depth image is not the size they give, or the pose is not a rigid motion
  /// (finite translation within kMaxPoseDistance, rotation orthonormal with determinant +1).
  void validate(const std::string& who) const;
};

/// The point of pixel (u, v) at depth z [m] in the camera frame C.
inline Eigen::Vector3d back_project(const Intrinsics& K, double u, double v, double z) {
  return {(u - K.cx) / K.fx * z, (v - K.cy) / K.fy * z, z};
}

}  // namespace hurdle::datasets
