#pragma once

/// @file
/// Exact shortest distances between SSVs and between their cores.
///
/// All six unordered pairs of core types (point, segment, triangle) are solved in closed form;
/// degenerate cores (zero-length segments, collinear triangles) are handled exactly. The kernels
/// allocate nothing and are inline where they are small, because the collision environment runs
/// them thousands of times per 2 ms control cycle.

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "geometry/ssv.hpp"

namespace hurdle::geometry {

/// Closest points between two cores and their squared distance.
struct CorePoints {
  Eigen::Vector3d p_A;      ///< on core A
  Eigen::Vector3d p_B;      ///< on core B
  double distance_squared;  ///< |p_B - p_A|^2 [m^2]
};

/// The shortest distance between two SSVs A and B with its witnesses, all in the frame the two
/// SSVs are expressed in.
struct SsvDistance {
  /// Signed distance [m]: core distance - r_A - r_B; negative when the volumes overlap.
  double distance;
  /// Distance of the cores [m], >= 0.
  double core_distance;
  Eigen::Vector3d p_core_A;  ///< witness point on A's core
  Eigen::Vector3d p_core_B;  ///< witness point on B's core
  /// p_core_A - r_A n_BA: on A's surface (the deepest point of A in B when overlapping).
  Eigen::Vector3d p_surface_A;
  /// p_core_B + r_B n_BA: on B's surface.
  Eigen::Vector3d p_surface_B;
  /// Unit separation direction, pointing from B to A: the gradient of `distance` with respect
  /// to a point moving with A (and minus the gradient for a point moving with B). With
  /// separated cores it is (p_core_A - p_core_B) / core_distance. When the cores touch or cross
  /// (core distance below kTouchingDistance) it is a deterministic, finite direction from the
  /// cores' shape: the normal of a triangle core, the common normal of two crossing segments, or
  /// a perpendicular of a segment, oriented from B's centroid towards A's; +z for two coincident
  /// points.
  Eigen::Vector3d n_BA;
};

/// Below this core distance [m] the direction (p_core_A - p_core_B) is not used for n_BA.
inline constexpr double kTouchingDistance = 1e-12;

namespace core {

namespace detail {
inline double clamp01(double x) { return std::min(std::max(x, 0.0), 1.0); }
// Squared segment lengths below this [m^2] count as points (length 1e-15 m).
inline constexpr double kPointLengthSquared = 1e-30;
// sin^2 of the angle below which two segments are treated as parallel. The cross-product form
// of the line parameters below keeps them accurate down to about this angle.
inline constexpr double kParallelSin2 = 1e-24;
}  // namespace detail

/// Closest point to p on the segment ab (a point if a == b).
inline Eigen::Vector3d closest_point_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                                const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = (p - a).dot(ab);
  if (t <= 0.0) return a;
  const double len2 = ab.squaredNorm();
  if (t >= len2) return b;
  return a + ab * (t / len2);
}

/// True if the triangle abc has no usable plane (collinear or coincident vertices).
inline bool is_degenerate_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                   const Eigen::Vector3d& c) {
  return !has_plane(a, b, c);
}

namespace detail {
// The nearest of a (degenerate) triangle's three edges to p.
inline Eigen::Vector3d closest_point_on_edges(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                              const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d q0 = closest_point_on_segment(p, a, b);
  const Eigen::Vector3d q1 = closest_point_on_segment(p, b, c);
  const Eigen::Vector3d q2 = closest_point_on_segment(p, c, a);
  const double d0 = (p - q0).squaredNorm();
  const double d1 = (p - q1).squaredNorm();
  const double d2 = (p - q2).squaredNorm();
  if (d0 <= d1 && d0 <= d2) return q0;
  return d1 <= d2 ? q1 : q2;
}
}  // namespace detail

/// Closest point to p on a triangle abc that has a plane (has_plane(a, b, c)): Ericson's
/// Voronoi-region walk. Degenerate triangles make its region tests unreliable: use
/// closest_point_on_triangle() for those.
inline Eigen::Vector3d closest_point_on_planar_triangle(const Eigen::Vector3d& p,
                                                        const Eigen::Vector3d& a,
                                                        const Eigen::Vector3d& b,
                                                        const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a;
  const Eigen::Vector3d ac = c - a;
  const Eigen::Vector3d ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + ab * (d1 / (d1 - d3));
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  }
  const double inv = 1.0 / (va + vb + vc);
  return a + ab * (vb * inv) + ac * (vc * inv);
}

/// Closest point to p on the triangle abc; degenerate triangles reduce to their edges.
inline Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                                 const Eigen::Vector3d& b,
                                                 const Eigen::Vector3d& c) {
  return has_plane(a, b, c) ? closest_point_on_planar_triangle(p, a, b, c)
                            : detail::closest_point_on_edges(p, a, b, c);
}

/// Point-point.
inline CorePoints point_point(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return {a, b, (b - a).squaredNorm()};
}

/// Point p (A) against the segment b0 b1 (B).
inline CorePoints point_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& b0,
                                const Eigen::Vector3d& b1) {
  const Eigen::Vector3d q = closest_point_on_segment(p, b0, b1);
  return {p, q, (q - p).squaredNorm()};
}

/// Point p (A) against the triangle b0 b1 b2 (B); `planar` as has_plane(b0, b1, b2) (an SSV
/// knows it already).
inline CorePoints point_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& b0,
                                 const Eigen::Vector3d& b1, const Eigen::Vector3d& b2,
                                 bool planar) {
  const Eigen::Vector3d q = planar ? closest_point_on_planar_triangle(p, b0, b1, b2)
                                   : detail::closest_point_on_edges(p, b0, b1, b2);
  return {p, q, (q - p).squaredNorm()};
}

/// Point p (A) against the triangle b0 b1 b2 (B).
inline CorePoints point_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& b0,
                                 const Eigen::Vector3d& b1, const Eigen::Vector3d& b2) {
  return point_triangle(p, b0, b1, b2, has_plane(b0, b1, b2));
}

/// Line parameters (s on A, t on B) of the closest points of segments a0 + s d1 and b0 + t d2,
/// s, t in [0, 1]; r = a0 - b0. Branch-free (random inputs make clamping branches mispredict).
///
/// The unconstrained line solution s0 = (b f - c e) / (a e - b^2); for near-parallel lines,
/// where both cancel, it is written through Lagrange's identity as n . (d2 x r) / |n|^2 with
/// n = d1 x d2, which stays accurate. Then one step of exact coordinate descent,
/// t = clamp(argmin_t), s = clamp(argmin_s): this reaches the constrained minimum from s0
/// (Ericson's clamping argument) and never increases the distance, so parallel lines (s0 = 0)
/// and degenerate segments (their parameter fixed at 0) are exact too.
inline Eigen::Vector2d segment_parameters(const Eigen::Vector3d& d1, const Eigen::Vector3d& d2,
                                          const Eigen::Vector3d& r) {
  using detail::clamp01;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double b = d1.dot(d2);
  const double c = d1.dot(r);
  const double f = d2.dot(r);
  // a e - b^2 and b f - c e are cheap but cancel for near-parallel lines; below sin^2 = 1e-6
  // both are recomputed in the cross-product form.
  double denom = a * e - b * b;
  double num = b * f - c * e;
  if (denom <= 1e-6 * a * e) {
    const Eigen::Vector3d n = d1.cross(d2);
    denom = n.squaredNorm();
    num = n.dot(d2.cross(r));
  }
  const bool skew = denom > detail::kParallelSin2 * a * e;
  const double inv_e = e > detail::kPointLengthSquared ? 1.0 / e : 0.0;
  const double inv_a = a > detail::kPointLengthSquared ? 1.0 / a : 0.0;
  const double s0 = skew ? clamp01(num / denom) : 0.0;
  const double t = clamp01((b * s0 + f) * inv_e);
  const double s = clamp01((b * t - c) * inv_a);
  return {s, t};
}

/// Segment a0 a1 (A) against segment b0 b1 (B). Exact for parallel, crossing and degenerate
/// segments.
inline CorePoints segment_segment(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1,
                                  const Eigen::Vector3d& b0, const Eigen::Vector3d& b1) {
  const Eigen::Vector3d d1 = a1 - a0;
  const Eigen::Vector3d d2 = b1 - b0;
  const Eigen::Vector2d st = segment_parameters(d1, d2, a0 - b0);
  const Eigen::Vector3d p = a0 + d1 * st.x();
  const Eigen::Vector3d q = b0 + d2 * st.y();
  return {p, q, (q - p).squaredNorm()};
}

/// Segment a0 a1 (A) against the triangle b0 b1 b2 (B).
CorePoints segment_triangle(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1,
                            const Eigen::Vector3d& b0, const Eigen::Vector3d& b1,
                            const Eigen::Vector3d& b2);

/// Triangle a0 a1 a2 (A) against the triangle b0 b1 b2 (B).
CorePoints triangle_triangle(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1,
                             const Eigen::Vector3d& a2, const Eigen::Vector3d& b0,
                             const Eigen::Vector3d& b1, const Eigen::Vector3d& b2);

/// Closest points between the cores of two SSVs, any types.
inline CorePoints closest_points(const Ssv& a, const Ssv& b);

}  // namespace core

namespace detail {
/// n_BA for touching or crossing cores (see SsvDistance::n_BA). Out of line: a rare path.
Eigen::Vector3d touching_direction(const Ssv& a, const Ssv& b);
}  // namespace detail

/// Turns closest core points into the SSV distance with surface witnesses and direction.
inline SsvDistance make_ssv_distance(const CorePoints& cp, const Ssv& a, const Ssv& b) {
  SsvDistance out;
  // From the witnesses themselves (not cp.distance_squared, which some kernels compute by
  // another route), so that |p_core_A - p_core_B| == core_distance and |n_BA| == 1 to rounding
  // (2 ulp).
  const Eigen::Vector3d d_BA = cp.p_A - cp.p_B;
  const double d2 = d_BA.squaredNorm();
  out.core_distance = std::sqrt(d2);
  out.distance = out.core_distance - a.radius() - b.radius();
  out.p_core_A = cp.p_A;
  out.p_core_B = cp.p_B;
  if (out.core_distance > kTouchingDistance) {
    // 1 / core_distance as core_distance / d2: the division then runs beside the sqrt instead
    // of after it (the kernels are bound by this latency), at 1 ulp more error.
    out.n_BA = d_BA * (out.core_distance * (1.0 / d2));
  } else {
    out.n_BA = detail::touching_direction(a, b);
  }
  out.p_surface_A = cp.p_A - a.radius() * out.n_BA;
  out.p_surface_B = cp.p_B + b.radius() * out.n_BA;
  return out;
}

/// The shortest distance between two SSVs, all pair types. Symmetric: distance(b, a) has the
/// same distance, the witnesses swapped and -n_BA (exactly so for pairs of different types).
inline SsvDistance distance(const Ssv& a, const Ssv& b);

namespace core {

inline CorePoints swapped(const CorePoints& cp) { return {cp.p_B, cp.p_A, cp.distance_squared}; }

namespace detail {
/// finish(closest points of the cores of a and b), called in the switch case of their pair type
/// so that each case has its own copy of `finish`: one call after the switch would make the
/// compiler pass every case's closest points through the stack.
template <typename Finish>
inline auto with_closest_points(const Ssv& a, const Ssv& b, Finish&& finish) {
  const auto& va = a.vertices();
  const auto& vb = b.vertices();
  switch (static_cast<int>(a.type()) * 3 + static_cast<int>(b.type())) {
    case 0:
      return finish(point_point(va[0], vb[0]));
    case 1:
      return finish(point_segment(va[0], vb[0], vb[1]));
    case 2:
      return finish(point_triangle(va[0], vb[0], vb[1], vb[2], b.planar()));
    case 3:
      return finish(swapped(point_segment(vb[0], va[0], va[1])));
    case 4:
      return finish(segment_segment(va[0], va[1], vb[0], vb[1]));
    case 5:
      return finish(segment_triangle(va[0], va[1], vb[0], vb[1], vb[2]));
    case 6:
      return finish(swapped(point_triangle(vb[0], va[0], va[1], va[2], a.planar())));
    case 7:
      return finish(swapped(segment_triangle(vb[0], vb[1], va[0], va[1], va[2])));
    default:
      return finish(triangle_triangle(va[0], va[1], va[2], vb[0], vb[1], vb[2]));
  }
}
}  // namespace detail

inline CorePoints closest_points(const Ssv& a, const Ssv& b) {
  return detail::with_closest_points(a, b, [](const CorePoints& cp) { return cp; });
}

}  // namespace core

inline SsvDistance distance(const Ssv& a, const Ssv& b) {
  return core::detail::with_closest_points(
      a, b, [&](const CorePoints& cp) { return make_ssv_distance(cp, a, b); });
}

}  // namespace hurdle::geometry
