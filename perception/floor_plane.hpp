#pragma once

/// @file
/// The support plane an obstacle stands on.

#include <Eigen/Core>

namespace hurdle::perception {

/// The support plane: n . p + offset = 0 with the unit normal n pointing up (towards the camera).
struct FloorPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;  ///< [m]
  int inliers = 0;      ///< inliers among every 2nd (valid) grid point
  bool found = false;   ///< false: no floor seen (then z = 0 of the frame is assumed)
  double height(const Eigen::Vector3d& p) const { return normal.dot(p) + offset; }
};

}  // namespace hurdle::perception
