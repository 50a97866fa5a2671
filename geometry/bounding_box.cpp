#include "geometry/bounding_box.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace hurdle::geometry {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

double cross2(const Vector2d& o, const Vector2d& a, const Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Wraps an angle into (-pi/4, pi/4]: a box is the same box turned by a quarter.
double wrap_quarter(double a) {
  constexpr double kQuarter = std::numbers::pi / 2.0;
  a = std::fmod(a, kQuarter);
  if (a <= -kQuarter / 2.0) a += kQuarter;
  if (a > kQuarter / 2.0) a -= kQuarter;
  return a;
}

void require_nonempty(const char* what, std::span<const Ssv> ssvs) {
  if (ssvs.empty()) {
    throw std::invalid_argument(std::string(what) + ": expected at least one SSV, got 0");
  }
}

}  // namespace

// Andrew's monotone chain, counter-clockwise without repeating the first point. Points strictly
// inside the octagon of the extreme points along x, y and the two diagonals are no hull vertices
// and are dropped first (Akl and Toussaint 1978), which leaves a cloud's sort a small fraction of
// its points.
std::vector<Vector2d> convex_hull_2d(std::vector<Vector2d> p) {
  if (p.size() > 64) {
    // Extremes along x, y, x + y and x - y (both ways), in counter-clockwise order of their
    // directions: +x, +x+y, +y, -x+y, -x, -x-y, -y, +x-y.
    std::array<std::size_t, 8> ext{};
    std::array<double, 8> best;
    best.fill(-std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double x = p[i].x(), y = p[i].y();
      const double v[8] = {x, x + y, y, y - x, -x, -x - y, -y, x - y};
      for (int k = 0; k < 8; ++k) {
        if (v[k] > best[k]) {
          best[k] = v[k];
          ext[k] = i;
        }
      }
    }
    // The octagon's distinct corners (an extreme point may serve several directions) and its
    // edges as inner normals: a point is dropped if it lies inside every edge by more than
    // rounding.
    std::array<Vector2d, 8> corner;
    std::size_t m = 0;
    for (int k = 0; k < 8; ++k) {
      const Vector2d& c = p[ext[static_cast<std::size_t>(k)]];
      if (m == 0 || c != corner[m - 1]) corner[m++] = c;
    }
    while (m > 1 && corner[m - 1] == corner[0]) --m;
    if (m >= 3) {
      std::array<Vector2d, 8> normal;
      std::array<double, 8> offset;
      double scale = 0.0;
      for (std::size_t k = 0; k < m; ++k) scale = std::max(scale, corner[k].cwiseAbs().maxCoeff());
      const double tol = 1e-12 * (1.0 + scale * scale);
      for (std::size_t k = 0; k < m; ++k) {
        const Vector2d e = corner[(k + 1) % m] - corner[k];
        normal[k] = Vector2d(-e.y(), e.x());  // left of the edge: inside
        offset[k] = normal[k].dot(corner[k]) + tol;
      }
      std::erase_if(p, [&](const Vector2d& q) {
        for (std::size_t k = 0; k < m; ++k) {
          if (!(normal[k].x() * q.x() + normal[k].y() * q.y() > offset[k])) return false;
        }
        return true;
      });
    }
  }
  std::sort(p.begin(), p.end(), [](const Vector2d& a, const Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  std::vector<Vector2d> hull(2 * p.size());
  std::size_t k = 0;
  for (const auto& q : p) {
    while (k >= 2 && cross2(hull[k - 2], hull[k - 1], q) <= 0.0) --k;
    hull[k++] = q;
  }
  for (std::size_t i = p.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross2(hull[k - 2], hull[k - 1], p[i]) <= 0.0) --k;
    hull[k++] = p[i];
  }
  hull.resize(k - 1);
  return hull;
}

Eigen::Isometry3d GravityAlignedBox::pose() const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = center;
  return X;
}

bool GravityAlignedBox::contains(const Vector3d& p_W, double margin) const {
  const Vector3d p_B = pose().inverse() * p_W;
  return (p_B.cwiseAbs() - 0.5 * size).maxCoeff() <= margin;
}

AxisAlignedBox axis_aligned_box(std::span<const Ssv> ssvs) {
  require_nonempty("axis_aligned_box", ssvs);
  AxisAlignedBox box{Vector3d::Constant(std::numeric_limits<double>::infinity()),
                     Vector3d::Constant(-std::numeric_limits<double>::infinity())};
  for (const Ssv& s : ssvs) {
    const Vector3d r = Vector3d::Constant(s.radius());
    for (int i = 0; i < s.vertex_count(); ++i) {
      box.min = box.min.cwiseMin(s.vertex(i) - r);
      box.max = box.max.cwiseMax(s.vertex(i) + r);
    }
  }
  return box;
}

GravityAlignedBox gravity_aligned_box(std::span<const Ssv> ssvs) {
  require_nonempty("gravity_aligned_box", ssvs);
  std::vector<Vector2d> footprint;
  for (const Ssv& s : ssvs) {
    for (int i = 0; i < s.vertex_count(); ++i) footprint.push_back(s.vertex(i).head<2>());
  }
  const std::vector<Vector2d> hull = convex_hull_2d(footprint);
  std::vector<double> candidates{0.0};
  const std::size_t edges = hull.size() < 2 ? 0 : (hull.size() == 2 ? 1 : hull.size());
  for (std::size_t i = 0; i < edges; ++i) {
    const Vector2d e = hull[(i + 1) % hull.size()] - hull[i];
    candidates.push_back(wrap_quarter(std::atan2(e.y(), e.x())));
  }

  // The extents along a direction come from the footprint's hull when every SSV has the same
  // radius (e.g. a cloud's points): O(hull) per candidate instead of O(points), which keeps a
  // cluster of a whole frame's pixels cheap. Otherwise every vertex with its own radius.
  double r_min = std::numeric_limits<double>::infinity(), r_max = -r_min;
  for (const Ssv& s : ssvs) {
    r_min = std::min(r_min, s.radius());
    r_max = std::max(r_max, s.radius());
  }
  std::vector<std::pair<Vector2d, double>> extreme;
  if (r_max - r_min <= 0.0 && !hull.empty()) {
    for (const Vector2d& p : hull) extreme.emplace_back(p, r_max);
  } else {
    for (const Ssv& s : ssvs) {
      for (int i = 0; i < s.vertex_count(); ++i) {
        extreme.emplace_back(s.vertex(i).head<2>(), s.radius());
      }
    }
  }
  GravityAlignedBox best;
  double best_area = std::numeric_limits<double>::infinity();
  for (double yaw : candidates) {
    const Vector2d u(std::cos(yaw), std::sin(yaw));
    const Vector2d v(-u.y(), u.x());
    double u_lo = std::numeric_limits<double>::infinity(), u_hi = -u_lo;
    double v_lo = u_lo, v_hi = -u_lo;
    for (const auto& [p, r] : extreme) {
      u_lo = std::min(u_lo, u.dot(p) - r);
      u_hi = std::max(u_hi, u.dot(p) + r);
      v_lo = std::min(v_lo, v.dot(p) - r);
      v_hi = std::max(v_hi, v.dot(p) + r);
    }
    const double area = (u_hi - u_lo) * (v_hi - v_lo);
    // Prefer the smaller turn among (numerically) equal areas.
    if (area < best_area * (1.0 - 1e-12) ||
        (area <= best_area * (1.0 + 1e-12) && std::abs(yaw) < std::abs(best.yaw))) {
      best_area = std::min(area, best_area);
      const Vector2d c = u * (0.5 * (u_lo + u_hi)) + v * (0.5 * (v_lo + v_hi));
      best.center = Vector3d(c.x(), c.y(), 0.0);
      best.size = Vector3d(u_hi - u_lo, v_hi - v_lo, 0.0);
      best.yaw = yaw;
    }
  }
  const AxisAlignedBox aabb = axis_aligned_box(ssvs);
  best.center.z() = aabb.center().z();
  best.size.z() = aabb.size().z();
  return best;
}

}  // namespace hurdle::geometry
