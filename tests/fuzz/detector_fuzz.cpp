// The detector (and the tracker after it) on arbitrary depth frames: size, intrinsics and pose
// from the first bytes, then raw float depths (NaN, inf, 0, negative and huge values included).
#include <cmath>

#include "perception/obstacle_detector.hpp"
#include "perception/tracker.hpp"
#include "tests/fuzz/fuzz_target.hpp"

HURDLE_FUZZ_TARGET(detector) {
  hurdle::fuzz::ByteReader in(data, size);
  hurdle::datasets::Frame f;
  // Up to 128 x 96: any size the detector accepts, small enough for many runs per second.
  f.intrinsics.width = 1 + in.take<std::uint8_t>() % 128;
  f.intrinsics.height = 1 + in.take<std::uint8_t>() % 96;
  const std::uint8_t flags = in.take<std::uint8_t>();
  if (flags & 1) {  // raw intrinsics, possibly invalid
    f.intrinsics.fx = in.take<float>();
    f.intrinsics.fy = in.take<float>();
    f.intrinsics.cx = in.take<float>();
    f.intrinsics.cy = in.take<float>();
  } else {  // a plausible camera of that size
    f.intrinsics.fx = f.intrinsics.fy = 0.82 * f.intrinsics.width;
    f.intrinsics.cx = 0.5 * (f.intrinsics.width - 1);
    f.intrinsics.cy = 0.5 * (f.intrinsics.height - 1);
  }
  if (flags & 2) {  // a pose: translation and a quaternion, raw (may be NaN or not unit)
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    const float t[3] = {in.take<float>(), in.take<float>(), in.take<float>()};
    const float q[4] = {in.take<float>(), in.take<float>(), in.take<float>(), in.take<float>()};
    Eigen::Quaterniond Q(q[0], q[1], q[2], q[3]);
    const double n = Q.norm();
    if ((flags & 4) && std::isfinite(n) && n > 1e-6) Q.coeffs() /= n;
    X.linear() = Q.toRotationMatrix();
    X.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
    f.X_WC = X;
  }
  f.depth = hurdle::datasets::DepthImage(f.intrinsics.width, f.intrinsics.height);
  // The rest: depths, as floats or (flags & 8) as 16-bit millimetres, repeated to fill.
  const std::size_t header = size - in.left();
  const std::size_t body = in.left();
  const auto byte_at = [&](std::size_t k) -> std::uint32_t { return data[header + k % body]; };
  for (std::size_t i = 0; i < f.depth.depth_m.size() && body > 0; ++i) {
    if (flags & 8) {
      f.depth.depth_m[i] = 0.001f * static_cast<float>(byte_at(2 * i) | byte_at(2 * i + 1) << 8);
    } else {
      const std::uint32_t bits = byte_at(4 * i) | byte_at(4 * i + 1) << 8 |
                                 byte_at(4 * i + 2) << 16 | byte_at(4 * i + 3) << 24;
      std::memcpy(&f.depth.depth_m[i], &bits, sizeof(float));
    }
  }
  static hurdle::perception::ObstacleDetector detector = [] {
    hurdle::perception::DetectorOptions o;
    o.keep_clouds = true;
    return hurdle::perception::ObstacleDetector(o);
  }();
  return hurdle::fuzz::guarded([&] {
    const hurdle::perception::FrameObstacles result = detector.detect(f);
    for (const auto& o : result.obstacles) {
      for (const auto& s : o.ssvs) {
        if (!std::isfinite(s.radius())) std::abort();  // a fit is finite or not there at all
      }
    }
    hurdle::perception::ObstacleTracker tracker;
    (void)tracker.update(result);
  });
}
