#include "datasets/sensor_model.hpp"

#include "geometry/check.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace hurdle::datasets {

SensorModel SensorModel::off() {
  SensorModel m;
  m.depth_noise = m.quantisation = m.range_limit = m.grazing = m.flying_pixels = false;
  return m;
}

void SensorModel::validate() const {
  auto check = [](const char* name, double v, double lo, double hi) {
    geometry::check_in_range("SensorModel", name, v, lo, hi);
  };
  check("sigma_per_z2", sigma_per_z2, 0.0, 1.0);
  check("baseline", baseline, 1e-4, 10.0);
  check("subpixel_steps", subpixel_steps, 1, 1024);
  check("min_range", min_range, 0.0, max_range);
  check("max_range", max_range, min_range, 1e4);
  check("max_incidence_deg", max_incidence_deg, 0.0, 90.0);
  check("flying_jump", flying_jump, 0.0, 100.0);
  check("flying_probability", flying_probability, 0.0, 1.0);
}

void SensorModel::apply(DepthImage& depth, const std::vector<float>& cos_incidence,
                        const Intrinsics& K, std::mt19937& rng) const {
  validate();
  if (grazing && cos_incidence.size() != depth.depth_m.size()) {
    throw std::invalid_argument("SensorModel::apply: grazing needs one incidence per pixel (" +
                                std::to_string(depth.depth_m.size()) + "), got " +
                                std::to_string(cos_incidence.size()));
  }
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int w = depth.width, h = depth.height;
  if (flying_pixels) {
    // Mixed pixels: a pixel on the near side of a jump blends with its far neighbour.
    const DepthImage exact = depth;
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const float z = exact.at(u, v);
        if (z <= 0) continue;
        float far = z;
        const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
        for (int k = 0; k < 4; ++k) {
          const int x = u + du[k], y = v + dv[k];
          if (x < 0 || y < 0 || x >= w || y >= h) continue;
          const float n = exact.at(x, y);
          if (n > far) far = n;
        }
        if (far - z > flying_jump * z && uniform(rng) < flying_probability) {
          depth.at(u, v) = static_cast<float>(z + (far - z) * uniform(rng));
        }
      }
    }
  }
  const double cos_max = std::cos(max_incidence_deg * M_PI / 180.0);
  const double fb = K.fx * baseline;
  for (std::size_t i = 0; i < depth.depth_m.size(); ++i) {
    double z = depth.depth_m[i];
    if (z <= 0) continue;
    if (quantisation) {
      const double d = std::round(fb / z * subpixel_steps) / subpixel_steps;
      z = d > 0 ? fb / d : 0.0;
    }
    if (depth_noise && z > 0) z += sigma_per_z2 * z * z * normal(rng);
    if (range_limit && (z < min_range || z > max_range)) z = 0.0;
    if (grazing && cos_incidence[i] < cos_max) z = 0.0;
    depth.depth_m[i] = (std::isfinite(z) && z > 0) ? static_cast<float>(z) : 0.0f;
  }
}

Eigen::Isometry3d CameraPath::pose_at(double t) const {
  // Optical frame looking along W's x (z_C = x_W, x_C = -y_W, y_C = -z_W), then pitched down.
  Eigen::Matrix3d R_level;
  R_level << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R_level * Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitX()).toRotationMatrix();
  X.translation() = start + Eigen::Vector3d(speed * t, 0.0, 0.0);
  return X;
}

}  // namespace hurdle::datasets
