#include "walking/support_polygon.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hurdle::walking {

namespace {

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

// Largest signed separation of b from a along a's outward edge normals.
double max_edge_separation(const ConvexPolygon& a, const ConvexPolygon& b) {
  double best = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < a.n; ++i) {
    const Eigen::Vector2d e = a.v[(i + 1) % a.n] - a.v[i];
    const double len = e.norm();
    if (len == 0.0) continue;
    const Eigen::Vector2d normal(e.y() / len, -e.x() / len);  // outward for counter-clockwise
    double lowest = std::numeric_limits<double>::infinity();
    for (int j = 0; j < b.n; ++j) lowest = std::min(lowest, normal.dot(b.v[j] - a.v[i]));
    best = std::max(best, lowest);
  }
  return best;
}

}  // namespace

ConvexPolygon foot_polygon(const FootPose& foot, double length, double width) {
  const double c = std::cos(foot.yaw), s = std::sin(foot.yaw);
  const Eigen::Vector2d o(foot.x, foot.y), ex(c, s), ey(-s, c);
  ConvexPolygon p;
  p.n = 4;
  p.v[0] = o - 0.5 * length * ex - 0.5 * width * ey;
  p.v[1] = o + 0.5 * length * ex - 0.5 * width * ey;
  p.v[2] = o + 0.5 * length * ex + 0.5 * width * ey;
  p.v[3] = o - 0.5 * length * ex + 0.5 * width * ey;
  return p;
}

ConvexPolygon convex_hull(const ConvexPolygon& a, const ConvexPolygon& b) {
  // Andrew's monotone chain over at most 16 points; the hull of two 4-gons has at most 8.
  std::array<Eigen::Vector2d, 16> pts;
  int m = 0;
  for (int i = 0; i < a.n; ++i) pts[m++] = a.v[i];
  for (int i = 0; i < b.n; ++i) pts[m++] = b.v[i];
  std::sort(pts.begin(), pts.begin() + m, [](const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
    return p.x() < q.x() || (p.x() == q.x() && p.y() < q.y());
  });
  std::array<Eigen::Vector2d, 32> h;
  int k = 0;
  for (int i = 0; i < m; ++i) {
    while (k >= 2 && cross(h[k - 1] - h[k - 2], pts[i] - h[k - 2]) <= 0.0) --k;
    h[k++] = pts[i];
  }
  for (int i = m - 2, lower = k + 1; i >= 0; --i) {
    while (k >= lower && cross(h[k - 1] - h[k - 2], pts[i] - h[k - 2]) <= 0.0) --k;
    h[k++] = pts[i];
  }
  ConvexPolygon out;
  out.n = std::min(k - 1, 8);
  for (int i = 0; i < out.n; ++i) out.v[i] = h[i];
  return out;
}

double signed_distance(const ConvexPolygon& poly, const Eigen::Vector2d& p) {
  // Inside a convex polygon the distance to the boundary is the smallest distance to an edge's
  // line; outside it is the distance to the nearest edge segment.
  bool inside = true;
  double to_line = std::numeric_limits<double>::infinity();
  double to_segment = std::numeric_limits<double>::infinity();
  for (int i = 0; i < poly.n; ++i) {
    const Eigen::Vector2d& a = poly.v[i];
    const Eigen::Vector2d& b = poly.v[(i + 1) % poly.n];
    const Eigen::Vector2d e = b - a;
    const double len = e.norm();
    if (len == 0.0) continue;
    const double d = cross(e, p - a) / len;  // > 0 on the inner (left) side
    if (d < 0.0) inside = false;
    to_line = std::min(to_line, d);
    to_segment = std::min(to_segment, segment_distance(p, a, b));
  }
  return inside ? to_line : -to_segment;
}

double separation(const ConvexPolygon& a, const ConvexPolygon& b) {
  const double sat = std::max(max_edge_separation(a, b), max_edge_separation(b, a));
  if (sat <= 0.0) return sat;
  // Apart: the distance is reached at a vertex of one polygon.
  double d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < a.n; ++i) d = std::min(d, -signed_distance(b, a.v[i]));
  for (int i = 0; i < b.n; ++i) d = std::min(d, -signed_distance(a, b.v[i]));
  return d;
}

}  // namespace hurdle::walking
