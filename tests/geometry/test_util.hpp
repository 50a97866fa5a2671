#pragma once

// Shared helpers for the geometry tests: seeded random SSVs with forced special cases, and
// independent (deliberately naive) references for "lies on the core" and sampled distances.

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "geometry/ssv.hpp"

namespace hurdle::geometry::test {

using Eigen::Vector3d;

class Random {
 public:
  explicit Random(unsigned seed) : rng_(seed) {}
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  /// log-uniform in [lo, hi]
  double log_uniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
  Vector3d unit() {
    Vector3d v;
    do {
      v = Vector3d(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    } while (v.squaredNorm() > 1.0 || v.squaredNorm() < 1e-6);
    return v.normalized();
  }
  Vector3d in_ball(double radius) { return unit() * radius * std::cbrt(uniform(0.0, 1.0)); }
  Eigen::Isometry3d pose(double max_translation) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = Eigen::AngleAxisd(uniform(-M_PI, M_PI), unit()).toRotationMatrix();
    X.translation() = in_ball(max_translation);
    return X;
  }

 private:
  std::mt19937 rng_;
};

/// Distance from p to the core of an SSV, by a route independent of geometry/distance.hpp:
/// segments by clamped projection, triangles by least-squares barycentric coordinates and, when
/// the projection falls outside, the nearest edge.
inline double naive_segment_distance(const Vector3d& p, const Vector3d& a, const Vector3d& b) {
  const Vector3d d = b - a;
  const double len2 = d.squaredNorm();
  double t = len2 > 0.0 ? (p - a).dot(d) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (a + t * d - p).norm();
}

inline double naive_core_distance(const Vector3d& p, const Ssv& s) {
  if (s.type() == SsvType::kPoint) return (p - s.vertex(0)).norm();
  if (s.type() == SsvType::kLine) return naive_segment_distance(p, s.vertex(0), s.vertex(1));
  const Vector3d &a = s.vertex(0), &b = s.vertex(1), &c = s.vertex(2);
  double best = std::min({naive_segment_distance(p, a, b), naive_segment_distance(p, b, c),
                          naive_segment_distance(p, c, a)});
  Eigen::Matrix<double, 3, 2> m;
  m << b - a, c - a;
  const Eigen::Matrix2d g = m.transpose() * m;
  if (std::abs(g.determinant()) > 1e-18 * g.trace() * g.trace()) {
    const Eigen::Vector2d uv = g.ldlt().solve(m.transpose() * (p - a));
    if (uv.x() >= 0 && uv.y() >= 0 && uv.sum() <= 1) best = std::min(best, (a + m * uv - p).norm());
  }
  return best;
}

/// Samples of a core with the covering radius h: every core point is within h of a sample.
struct CoreSamples {
  std::vector<Vector3d> points;
  double covering_radius;
};

inline CoreSamples sample_core(const Ssv& s, int n) {
  CoreSamples out;
  const Vector3d& a = s.vertex(0);
  if (s.type() == SsvType::kPoint) {
    out.points = {a};
    out.covering_radius = 0.0;
  } else if (s.type() == SsvType::kLine) {
    const Vector3d& b = s.vertex(1);
    for (int i = 0; i <= n; ++i) out.points.push_back(a + (b - a) * (double(i) / n));
    out.covering_radius = 0.5 * (b - a).norm() / n;
  } else {
    const Vector3d &b = s.vertex(1), &c = s.vertex(2);
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        out.points.push_back(a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n));
      }
    }
    // Any point of a sub-triangle is within its longest edge of each of its corners.
    out.covering_radius = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()}) / n;
  }
  return out;
}

/// The largest extent of a core (for scaling tolerances).
inline double core_scale(const Ssv& s) {
  double e = 0.0;
  for (int i = 0; i < s.vertex_count(); ++i) {
    for (int j = 0; j < s.vertex_count(); ++j) e = std::max(e, (s.vertex(i) - s.vertex(j)).norm());
  }
  return e;
}

/// A random SSV of `type` around `center` with core extent `size` [m]; `special` picks a forced
/// degenerate shape for lines (zero length) and triangles (collinear, collapsed).
inline Ssv random_ssv(Random& rnd, SsvType type, const Vector3d& center, double size) {
  const double r = rnd.chance(0.1) ? 0.0 : rnd.uniform(0.0, size);
  const Vector3d a = center + rnd.in_ball(size / 2);
  if (type == SsvType::kPoint) return Ssv::point(a, r);
  const Vector3d b = center + rnd.in_ball(size / 2);
  if (type == SsvType::kLine) return rnd.chance(0.03) ? Ssv::line(a, a, r) : Ssv::line(a, b, r);
  const double which = rnd.uniform(0, 1);
  if (which < 0.03) return Ssv::triangle(a, b, a + (b - a) * rnd.uniform(-0.5, 1.5), r);
  if (which < 0.05) return Ssv::triangle(a, a, a, r);
  if (which < 0.07) return Ssv::triangle(a, b, b, r);
  return Ssv::triangle(a, b, center + rnd.in_ball(size / 2), r);
}

/// The plane basis (u, v) of a unit normal n.
inline void plane_basis(const Vector3d& n, Vector3d* u, Vector3d* v) {
  *u = n.unitOrthogonal();
  *v = n.cross(*u);
}

/// A pair of SSVs of the given types with forced special cases: parallel and collinear
/// segments, coplanar triangles, segments parallel to or in a triangle's plane, piercing
/// segments, identical primitives, touching cores, and generic random placements at distances
/// from overlapping to well apart. Positions up to 10 m from the origin, sizes 1 mm to 2 m.
inline std::pair<Ssv, Ssv> random_pair(Random& rnd, SsvType ta, SsvType tb, std::string* kind) {
  const Vector3d c = rnd.in_ball(10.0);
  const double size_a = rnd.log_uniform(1e-3, 2.0);
  const double size_b =
      rnd.chance(0.5) ? size_a * rnd.uniform(0.5, 2.0) : rnd.log_uniform(1e-3, 2.0);
  const double gap = (size_a + size_b) * rnd.uniform(0.0, 1.5);
  const Ssv a = random_ssv(rnd, ta, c, size_a);
  const double which = rnd.uniform(0, 1);
  *kind = "generic";
  if (which < 0.05 && ta == tb) {
    *kind = "identical";
    return {a, a};
  }
  const Vector3d cb = c + rnd.unit() * gap;
  Ssv b = random_ssv(rnd, tb, cb, size_b);
  const double rb = b.radius();
  if (which < 0.30 && ta != SsvType::kPoint && tb != SsvType::kPoint) {
    // Forced alignment of B's core with A's: parallel segments / coplanar triangles.
    const Vector3d a0 = a.vertex(0), a1 = a.vertex(1);
    if (ta == SsvType::kLine || core_scale(a) == 0.0) {
      const Vector3d d = a1 - a0;
      const Vector3d off =
          rnd.chance(0.3) ? Vector3d(Vector3d::Zero()) : Vector3d(rnd.unit() * rnd.uniform(0, gap));
      const Vector3d b0 = a0 + off + d * rnd.uniform(-1.5, 1.5);
      const Vector3d b1 = b0 + d * rnd.uniform(-2.0, 2.0);
      *kind = off.isZero() ? "collinear" : "parallel";
      if (tb == SsvType::kLine) return {a, Ssv::line(b0, b1, rb)};
      // Triangle B containing a direction parallel to A's segment.
      return {a, Ssv::triangle(b0, b1, b0 + rnd.in_ball(size_b), rb)};
    }
    // A is a triangle: put B's core into A's plane or parallel to it.
    Vector3d n = (a.vertex(1) - a.vertex(0)).cross(a.vertex(2) - a.vertex(0));
    if (n.norm() == 0.0) n = rnd.unit();
    n.normalize();
    Vector3d u, v;
    plane_basis(n, &u, &v);
    const double h = rnd.chance(0.4) ? 0.0 : rnd.uniform(-gap, gap);
    auto in_plane = [&]() {
      return a.vertex(0) + n * h + u * rnd.uniform(-size_a, size_a) +
             v * rnd.uniform(-size_a, size_a);
    };
    *kind = h == 0.0 ? "coplanar" : "parallel-plane";
    if (tb == SsvType::kLine) {
      if (rnd.chance(0.3)) {
        *kind = "piercing";
        const Vector3d x =
            a.vertex(0) + (a.vertex(1) - a.vertex(0)) * 0.3 + (a.vertex(2) - a.vertex(0)) * 0.3;
        const Vector3d d = rnd.unit() * size_b;
        return {a, Ssv::line(x - d * rnd.uniform(0.1, 1), x + d * rnd.uniform(0.1, 1), rb)};
      }
      return {a, Ssv::line(in_plane(), in_plane(), rb)};
    }
    return {a, Ssv::triangle(in_plane(), in_plane(), in_plane(), rb)};
  }
  if (which < 0.40) {
    // Touching cores: B's first vertex on A's core.
    *kind = "touching";
    Vector3d on_a = a.vertex(0);
    if (a.type() != SsvType::kPoint) {
      const double s = rnd.uniform(0, 1);
      on_a = a.vertex(0) + (a.vertex(1) - a.vertex(0)) * s;
      if (a.type() == SsvType::kTriangle) on_a += (a.vertex(2) - on_a) * rnd.uniform(0, 1);
    }
    if (tb == SsvType::kPoint) return {a, Ssv::point(on_a, rb)};
    if (tb == SsvType::kLine) return {a, Ssv::line(on_a, b.vertex(1), rb)};
    return {a, Ssv::triangle(on_a, b.vertex(1), b.vertex(2), rb)};
  }
  return {a, b};
}

}  // namespace hurdle::geometry::test
