#include "datasets/frame.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace hurdle::datasets {

void Frame::validate(const std::string& who) const {
  intrinsics.validate();
  if (depth.width != intrinsics.width || depth.height != intrinsics.height ||
      depth.depth_m.size() != static_cast<std::size_t>(intrinsics.width) * intrinsics.height) {
    throw std::invalid_argument(who + ": expected a " + std::to_string(intrinsics.width) + "x" +
                                std::to_string(intrinsics.height) +
                                " depth image (the intrinsics), got " +
                                std::to_string(depth.width) + "x" + std::to_string(depth.height) +
                                " with " + std::to_string(depth.depth_m.size()) + " values");
  }
  if (X_WC) {
    const Eigen::Vector3d t = X_WC->translation();
    if (!t.allFinite() || t.norm() > kMaxPoseDistance) {
      std::ostringstream s;
      s << who << ": expected a camera position within " << kMaxPoseDistance
        << " m of the origin, got (" << t.transpose() << ")";
      throw std::invalid_argument(s.str());
    }
    const Eigen::Matrix3d R = X_WC->linear();
    const double error = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (!(error < 1e-4) || !(R.determinant() > 0.0)) {
      std::ostringstream s;
      s << who << ": expected the camera pose's rotation to be orthonormal with determinant +1, "
        << "got |R^T R - I| = " << error << " and det R = " << R.determinant();
      throw std::invalid_argument(s.str());
    }
  }
}

void Intrinsics::validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("Intrinsics: " + what); };
  auto positive = [&](const char* name, double v) {
    if (!std::isfinite(v) || v <= 0.0) {
      std::ostringstream s;
      s << name << " must be finite and > 0, got " << v;
      fail(s.str());
    }
  };
  positive("fx", fx);
  positive("fy", fy);
  if (width <= 0 || height <= 0) {
    fail("image size must be positive, got " + std::to_string(width) + "x" +
         std::to_string(height));
  }
  if (!std::isfinite(cx) || !std::isfinite(cy) || cx < 0 || cy < 0 || cx > width || cy > height) {
    std::ostringstream s;
    s << "principal point must lie in the " << width << "x" << height << " image, got (" << cx
      << ", " << cy << ")";
    fail(s.str());
  }
}

std::size_t DepthImage::valid_count() const {
  return static_cast<std::size_t>(
      std::count_if(depth_m.begin(), depth_m.end(), [](float z) { return z > 0.0f; }));
}

}  // namespace hurdle::datasets
