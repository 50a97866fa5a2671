#include "perception/tum_baseline.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <Eigen/Eigenvalues>

namespace hurdle::perception {
namespace {

using Eigen::Vector3d;

Vector3d mean_of(std::span<const Vector3d> p) {
  Vector3d m = Vector3d::Zero();
  for (const auto& x : p) m += x;
  return m / static_cast<double>(p.size());
}

geometry::Ssv sphere_around(std::span<const Vector3d> p, double margin) {
  const Vector3d c = mean_of(p);
  double r = 0.0;
  for (const auto& x : p) r = std::max(r, (x - c).norm());
  return geometry::Ssv::point(c, r + margin);
}

}  // namespace

SsvCandidate fit_tum_heuristic(std::span<const Vector3d> points, double margin) {
  if (points.empty())
    throw std::invalid_argument("fit_tum_heuristic: expected at least one point, got 0");
  const Vector3d c = mean_of(points);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& x : points) cov += (x - c) * (x - c).transpose();
  cov /= static_cast<double>(points.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Vector3d l = eig.eigenvalues();  // ascending
  const double l1 = l[2], l2 = l[1], l3 = l[0];
  const Vector3d axis = eig.eigenvectors().col(2);
  SsvCandidate out;
  if (!(l1 > 0.0)) {
    out.kind = "point";
    out.ssvs = {sphere_around(points, margin)};
  } else if (l2 / l1 < 0.25) {
    // Capsule along the principal axis through the centroid, over the points' extent.
    double t0 = std::numeric_limits<double>::infinity(), t1 = -t0, r = 0.0;
    for (const auto& x : points) {
      const Vector3d d = x - c;
      const double t = axis.dot(d);
      t0 = std::min(t0, t);
      t1 = std::max(t1, t);
      r = std::max(r, (d - axis * t).norm());
    }
    out.kind = "line";
    out.ssvs = {geometry::Ssv::line(c + axis * t0, c + axis * t1, r + margin)};
  } else if (l2 / l1 > 0.6 && l3 / l1 > 0.1) {
    out.kind = "point";
    out.ssvs = {sphere_around(points, margin)};
  } else {
    std::vector<Vector3d> a, b;
    for (const auto& x : points) (axis.dot(x - c) < 0.0 ? a : b).push_back(x);
    out.kind = "two points";
    if (!a.empty()) out.ssvs.push_back(sphere_around(a, margin));
    if (!b.empty()) out.ssvs.push_back(sphere_around(b, margin));
  }
  for (const auto& s : out.ssvs) out.volume += ssv_volume(s);  // a bound of the union's volume
  return out;
}

}  // namespace hurdle::perception
