#pragma once

/// @file
/// Closed triangle meshes of SSV surfaces, for pictures, PLY export and ground-truth checks.

#include <array>
#include <filesystem>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "geometry/ssv.hpp"

namespace hurdle::geometry {

/// An indexed triangle mesh; triangles wind counter-clockwise seen from outside.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;

  /// Appends another mesh (indices shifted).
  void append(const TriangleMesh& other);
  /// Signed volume enclosed (positive for outward-wound closed meshes) [m^3].
  double volume() const;
};

/// A tessellated SSV surface and the bound on its deviation from the true surface.
struct SsvMesh {
  TriangleMesh mesh;
  /// Every point of the mesh lies inside the SSV and within this distance [m] of its surface;
  /// every vertex lies on the surface.
  double max_deviation;
};

/// Tessellates an SSV's surface as a closed mesh within `max_deviation` [m] of it.
///
/// The surface point with outward normal u is s(u) = c(u) + r u, where c(u) is the core's
/// vertex farthest along u. Mapping a geodesic (icosahedral) subdivision of the unit sphere
/// through s gives a closed mesh with the sphere's topology whose vertices lie on the surface
/// and whose facets lie inside the SSV (it is convex). The deviation is computed exactly: a
/// facet's deepest point below the surface is r minus the facet's distance to the core. The
/// level is the coarsest that meets `max_deviation`, at most 7 (327,680 triangles). Throws
/// std::invalid_argument if `max_deviation` is not positive or cannot be met at level 7.
SsvMesh tessellate(const Ssv& ssv, double max_deviation);

/// Writes a mesh as ASCII PLY (vertices and faces). Throws std::runtime_error naming the path
/// if it cannot be written.
void write_ply(const std::filesystem::path& path, const TriangleMesh& mesh);

}  // namespace hurdle::geometry
