#pragma once

/// @file
/// Exact distances between convex solids (boxes, true cylinders) and triangles by GJK
/// (Gilbert, Johnson and Keerthi, "A fast procedure for computing the distance between complex
/// objects in three-dimensional space", IEEE J. Robotics and Automation, 1988) with exact support
/// functions: the cylinder's is analytic, so no faceting enters the result. Polytope pairs (box,
/// triangle) terminate with the exact distance; a cylinder's distance converges to within the
/// reported error bound (1e-10 m unless the iteration limit is hit).

#include <limits>

#include <Eigen/Geometry>

namespace hurdle::geometry {

/// A convex solid in some frame F (the frame its pose is expressed in): a box or a true
/// (circular) cylinder whose axis is its own z.
struct ConvexSolid {
  enum class Kind { kBox, kCylinder };
  Kind kind = Kind::kBox;
  /// X_FS: the solid's frame S (centre at S's origin) in F.
  Eigen::Isometry3d X_FS = Eigen::Isometry3d::Identity();
  /// Box: half edge lengths along S's x, y, z. Cylinder: (radius, radius, half length).
  Eigen::Vector3d half = Eigen::Vector3d::Zero();

  /// A box with full edge lengths `size` [m]. Throws std::invalid_argument unless every edge is
  /// finite and >= 0 and the pose finite.
  static ConvexSolid box(const Eigen::Isometry3d& X_FS, const Eigen::Vector3d& size);
  /// A cylinder of `radius` and full `length` [m] along S's z, centred on S's origin. Throws
  /// std::invalid_argument unless both are finite and >= 0 and the pose finite.
  static ConvexSolid cylinder(const Eigen::Isometry3d& X_FS, double radius, double length);

  /// The solid's point farthest along d_F (any length; a point of the solid for d = 0).
  Eigen::Vector3d support(const Eigen::Vector3d& d_F) const;
  /// How far the solid reaches from its centre along the unit direction u_F [m]: the support
  /// function minus the centre's, at most bounding_radius().
  double reach(const Eigen::Vector3d& u_F) const;
  /// Radius of the smallest ball about the centre that holds the solid [m].
  double bounding_radius() const;
  /// The exact axis-aligned bounding box in F.
  Eigen::AlignedBox3d aabb() const;
  /// True if p_F lies in the closed solid.
  bool contains(const Eigen::Vector3d& p_F) const;
  /// The same solid expressed in frame G: X_GF * X_FS.
  ConvexSolid transformed(const Eigen::Isometry3d& X_GF) const;
};

/// The distance between a solid A and a convex B (a triangle or another solid) in their common
/// frame, with witness points.
struct ConvexDistance {
  /// Shortest distance [m] >= 0; 0 when they touch or intersect.
  double distance = 0.0;
  /// True when the closed sets share a point (distance 0). No penetration depth is estimated.
  bool intersecting = false;
  Eigen::Vector3d p_A = Eigen::Vector3d::Zero();  ///< witness on A (a common point if intersecting)
  Eigen::Vector3d p_B = Eigen::Vector3d::Zero();  ///< witness on B, |p_A - p_B| = distance
  /// distance minus a proven lower bound of the true distance [m] (0 for exact polytope results).
  double error_bound = 0.0;
  int iterations = 0;
  /// True when the iteration stopped early because the distance was proven to exceed the
  /// caller's cutoff; `distance` is then that proven lower bound (> cutoff), not the distance.
  bool beyond_cutoff = false;
};

/// Solid A against the triangle abc (any: degenerate triangles are segments or points). With a
/// finite `cutoff` [m] GJK stops as soon as its lower bound exceeds it (see beyond_cutoff): for
/// searches that only need distances below a running best.
ConvexDistance convex_distance(const ConvexSolid& a, const Eigen::Vector3d& t0,
                               const Eigen::Vector3d& t1, const Eigen::Vector3d& t2,
                               double cutoff = std::numeric_limits<double>::infinity());

/// Solid A against solid B.
ConvexDistance convex_distance(const ConvexSolid& a, const ConvexSolid& b);

}  // namespace hurdle::geometry
