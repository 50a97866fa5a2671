#pragma once

/// @file
/// Bounding boxes of SSV sets: what step planning reads an obstacle's size from.

#include <span>
#include <vector>

#include <Eigen/Geometry>

#include "geometry/ssv.hpp"

namespace hurdle::geometry {

/// An axis-aligned box [min, max] in the SSVs' frame.
struct AxisAlignedBox {
  Eigen::Vector3d min;
  Eigen::Vector3d max;
  Eigen::Vector3d center() const { return 0.5 * (min + max); }
  Eigen::Vector3d size() const { return max - min; }
};

/// A box rotated about the vertical (z) axis only, in W.
struct GravityAlignedBox {
  Eigen::Vector3d center;  ///< centre in W [m]
  /// Extents along the box's own x, y and z axes [m]. With yaw in (-pi/4, pi/4], size.x is the
  /// depth along the walking direction (W's x), size.y the width and size.z the height.
  Eigen::Vector3d size;
  double yaw = 0.0;  ///< angle of the box's x axis about +z from W's x [rad], in (-pi/4, pi/4]
  /// X_WB: the box frame B at the centre, rotated by yaw.
  Eigen::Isometry3d pose() const;
  double bottom() const { return center.z() - 0.5 * size.z(); }  ///< lowest z [m]
  double top() const { return center.z() + 0.5 * size.z(); }     ///< highest z [m]
  /// True if p_W lies inside the box, grown by `margin` [m].
  bool contains(const Eigen::Vector3d& p_W, double margin = 0.0) const;
};

/// The convex hull of planar points, counter-clockwise from the lowest-x (then lowest-y) point,
/// without collinear points (Andrew's monotone chain, the interior of the extreme points'
/// octagon dropped first). Fewer than three distinct points: those points.
std::vector<Eigen::Vector2d> convex_hull_2d(std::vector<Eigen::Vector2d> points);

/// The smallest axis-aligned box enclosing every SSV (exact: each vertex grown by its radius).
/// Throws std::invalid_argument on an empty set.
AxisAlignedBox axis_aligned_box(std::span<const Ssv> ssvs);

/// A gravity-aligned box enclosing every SSV. The yaw is chosen among the directions of the
/// edges of the convex hull of the cores' footprint (rotating calipers), minimising the
/// footprint area (width + 2r) (depth + 2r) with each SSV's own radius; z spans the lowest to
/// the highest point. Enclosure is exact whatever the yaw. Throws on an empty set.
GravityAlignedBox gravity_aligned_box(std::span<const Ssv> ssvs);

}  // namespace hurdle::geometry
