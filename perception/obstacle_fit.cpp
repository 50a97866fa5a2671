#include "perception/obstacle_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "geometry/check.hpp"
#include "perception/ssv_fit.hpp"
#include "perception/tum_baseline.hpp"

namespace hurdle::perception {

using Eigen::Vector3d;

void FitOptions::validate() const {
  auto check = [](const char* name, double v, double lo, double hi) {
    geometry::check_in_range("FitOptions", name, v, lo, hi);
  };
  check("margin", margin, 0.0, 1.0);
  check("noise_sigma_per_z2", noise_sigma_per_z2, 0.0, 1.0);
  check("foot_band", foot_band, 0.0, 10.0);
  check("cluster_tolerance", cluster_tolerance, 0.0, 10.0);
  check("max_ssvs", max_ssvs, 1, 3);
  check("box_weight", box_weight, 0.0, 100.0);
}

double fit_margin(double range, const FitOptions& o) {
  return std::max(o.margin, 3.0 * o.noise_sigma_per_z2 * range * range);
}

ObstacleFit fit_obstacle(const ObstaclePoints& in, const FloorPlane& floor, const FitOptions& o) {
  o.validate();
  if (in.measured.empty()) {
    throw std::invalid_argument("fit_obstacle: expected at least one measured point, got 0");
  }
  if (!std::isfinite(in.range) || in.range < 0.0) {
    throw std::invalid_argument("fit_obstacle: range must be finite and >= 0 m, got " +
                                std::to_string(in.range));
  }
  ObstacleFit out;
  out.margin = fit_margin(in.range, o);
  out.overlap = o.cluster_tolerance + 0.02 * in.range;
  // The measured points, the feet of the lowest ones (the floor cut removed the obstacle's
  // bottom), the strip; then the unseen points, which the box does not hold.
  std::vector<Vector3d> pts;
  pts.reserve(2 * in.measured.size() + in.strip.size() + in.unseen.size());
  for (const auto& p : in.measured) {
    pts.push_back(p);
    const double h = floor.height(p);
    if (h < o.foot_band) pts.push_back(p - floor.normal * h);
  }
  pts.insert(pts.end(), in.strip.begin(), in.strip.end());
  std::vector<geometry::Ssv> box;
  box.reserve(pts.size());
  for (const auto& p : pts) box.push_back(geometry::Ssv::point(p, 0.0));
  out.box = geometry::gravity_aligned_box(box);
  if (o.include_unseen) pts.insert(pts.end(), in.unseen.begin(), in.unseen.end());
  out.fitted_points = static_cast<int>(pts.size());
  if (o.method == FitMethod::kTumHeuristic) {
    const SsvCandidate c = fit_tum_heuristic(pts, out.margin);
    out.ssvs = c.ssvs;
    out.kind = c.kind;
    out.volume = c.volume;
    return out;
  }
  const Vector3d up = o.slab ? floor.normal : Vector3d::Zero();
  const SsvFit fit = fit_ssvs(pts, out.margin, o.max_ssvs, out.overlap, up);
  // The score: the SSVs' volume plus box_weight times their box aligned with W (the extent SSTA
  // reads along and across the walk, and up); a candidate with more SSVs
  // than the best so far has to beat it by the same gain as in fit_ssvs.
  const SsvCandidate* best = &fit.best();
  if (o.box_weight > 0.0) {
    double best_score = std::numeric_limits<double>::infinity();
    best = nullptr;
    for (const SsvCandidate& c : fit.candidates) {
      const geometry::AxisAlignedBox b = geometry::axis_aligned_box(c.ssvs);
      const double score = c.volume + o.box_weight * (b.max - b.min).prod();
      const double factor = best && c.ssvs.size() > best->ssvs.size() ? kSsvSetGain : 1.0;
      if (!best || score < factor * best_score) {
        best = &c;
        best_score = score;
      }
    }
  }
  out.ssvs = best->ssvs;
  out.kind = best->kind;
  out.volume = best->volume;
  return out;
}

}  // namespace hurdle::perception
