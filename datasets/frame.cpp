#include "datasets/frame.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace hurdle::datasets {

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
