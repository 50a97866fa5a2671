#pragma once

/// @file
/// Support polygons on the floor and the signed distance of a point (the ZMP margin).

#include <array>

#include <Eigen/Core>

#include "walking/footstep.hpp"

namespace hurdle::walking {

/// A convex polygon in the floor plane (W's xy), counter-clockwise, at most 8 vertices.
struct ConvexPolygon {
  std::array<Eigen::Vector2d, 8> v;
  int n = 0;
};

/// The sole rectangle of a foot: `length` along the foot's x, `width` along its y [m].
ConvexPolygon foot_polygon(const FootPose& foot, double length, double width);

/// Convex hull of two convex polygons (the double-support polygon of two feet).
ConvexPolygon convex_hull(const ConvexPolygon& a, const ConvexPolygon& b);

/// Signed distance of p to the boundary [m]: > 0 inside (the margin, the distance to the nearest
/// edge), < 0 outside (minus the distance to the polygon), 0 on the boundary. Needs n >= 3.
double signed_distance(const ConvexPolygon& polygon, const Eigen::Vector2d& p);

/// Separation of two convex polygons [m]: their distance when apart, <= 0 when they overlap
/// (the largest separation along an edge normal, minus the depth of the overlap along it).
double separation(const ConvexPolygon& a, const ConvexPolygon& b);

}  // namespace hurdle::walking
