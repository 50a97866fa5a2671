#pragma once

/// @file
/// Exact distances between convex solids (boxes, true cylinders) and triangles by GJK
/// (Gilbert, Johnson and Keerthi, "A fast procedure for computing the distance between complex
/// objects in three-dimensional space", IEEE J. Robotics and Automation, 1988) with exact support
/// functions: the cylinder's is analytic, so no faceting enters the result. Polytope pairs (box,
/// triangle) terminate with the exact distance; a cylinder's distance converges to within the
/// reported error bound (1e-10 m unless the iteration limit is hit).

#include <array>
#include <limits>
#include <span>
#include <vector>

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

/// Solid A against the convex hull of `points` (at least one; e.g. the vertices of a closed
/// convex mesh, whose volume the hull is), with `cutoff` as above. Each support evaluation scans
/// every point.
ConvexDistance convex_distance(const ConvexSolid& a, std::span<const Eigen::Vector3d> points,
                               double cutoff = std::numeric_limits<double>::infinity());

/// A convex polytope as the vertices of a closed convex triangle mesh with the mesh's edges, for
/// support points by hill climbing (Cameron, "Enhancing GJK: computing minimum and penetration
/// distances between convex polyhedra", ICRA 1997): on a convex surface a vertex no neighbour
/// improves on is farthest along the direction, because the edges at a vertex (or at a point on an
/// edge) span the polytope's tangent cone there. Only at a vertex inside a flat face (all its
/// edges in one plane) does a level neighbour leave it open: there the support scans every vertex.
struct ConvexPolytope {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<int> offsets;  ///< neighbours of vertex i: neighbors[offsets[i] .. offsets[i+1])
  std::vector<int> neighbors;
  std::vector<char> flat;  ///< per vertex: its edges lie in one plane (inside a face)
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< mean of the vertices (GJK's first guess)
  /// The vertices farthest along the 6 axis and 8 diagonal directions: where a climb starts.
  std::array<int, 14> seeds{};

  /// The referenced vertices and the edges of `triangles` over `vertices` (the caller vouches
  /// that they bound a convex volume). Throws std::invalid_argument on an index out of range or
  /// no triangle.
  static ConvexPolytope from_mesh(std::span<const Eigen::Vector3d> vertices,
                                  std::span<const std::array<int, 3>> triangles);
  /// Index of a vertex farthest along d, hill climbing from vertex `start` (< 0: from the best
  /// of the seeds).
  int support_index(const Eigen::Vector3d& d, int start = -1) const;
};

/// Solid A against a convex polytope, with `cutoff` as above.
ConvexDistance convex_distance(const ConvexSolid& a, const ConvexPolytope& b,
                               double cutoff = std::numeric_limits<double>::infinity());

/// Solid A against solid B.
ConvexDistance convex_distance(const ConvexSolid& a, const ConvexSolid& b);

}  // namespace hurdle::geometry
