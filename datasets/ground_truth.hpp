#pragma once

/// @file
/// Exact ground-truth clearance of convex solids (e.g. a robot's true link geometry) to a
/// scene's true obstacle meshes and to the floor. Embree's BVH stays inside the .cpp (pimpl).

#include <memory>
#include <span>
#include <vector>

#include <Eigen/Geometry>

#include "datasets/scene.hpp"
#include "geometry/convex_distance.hpp"

namespace hurdle::datasets {

/// One solid's clearance (see TrueClearance::query).
struct SolidClearance {
  /// Least distance [m] to any obstacle's closed surface or volume: 0 when the solid touches or
  /// penetrates an obstacle (`intersecting`), options.max_distance when nothing is within it
  /// (`beyond`: then it is only a lower bound).
  double distance = 0.0;
  bool intersecting = false;
  bool beyond = false;
  int obstacle_id = -1;  ///< the nearest obstacle's id; -1 when beyond
  Eigen::Vector3d p_solid_W = Eigen::Vector3d::Zero();     ///< witness on the solid
  Eigen::Vector3d p_obstacle_W = Eigen::Vector3d::Zero();  ///< witness on the obstacle
  /// Signed height [m] of the solid's lowest point above the floor plane z = 0 (negative below
  /// it) and that point. The floor is the whole plane (Scene::floor_half_extent is for pictures).
  double floor_distance = 0.0;
  Eigen::Vector3d p_floor_W = Eigen::Vector3d::Zero();
};

/// The scene's true obstacle meshes, each in its own frame O with one Embree BVH, queried with
/// convex solids in W at a time t: a solid is moved into every obstacle's frame at t
/// (SceneObstacle::pose_at), so moving obstacles need no rebuild.
///
/// Per solid, obstacles are visited in the order of a lower bound (the gap between the solid's
/// AABB and the obstacle's in W) and skipped when it, or the gap between the solid's AABB in O and
/// the mesh's, is not below the running best. A closed convex mesh (Options::convex_hulls) is
/// then measured by one GJK against the convex polytope of its vertices and edges. Any other mesh
/// by its Embree BVH: rtcPointQuery collects the triangles within ub + R of the solid's centre c
/// (R its bounding radius; ub an upper bound of the distance from c's and the solid's support
/// point's distances to the triangles so far, shrinking the query as it falls), each with the
/// lower bound max(|c - q| - reach(n), AABB gap) (q the triangle's point nearest c, n the unit
/// direction to it); the candidates are then measured exactly (geometry::convex_distance) best
/// first, until the next lower bound is not below the best distance. A solid that meets no
/// triangle may still lie wholly inside a closed non-convex obstacle: that is decided by ray
/// parity of its centre (only where its AABB lies in the obstacle's). An obstacle wholly inside
/// the solid is found by the distances themselves (the solid is a volume; so is a convex
/// polytope). Open meshes (an edge not shared by exactly two triangles) get no parity test.
/// Thread-compatible: const methods may run concurrently.
class TrueClearance {
 public:
  struct Options {
    /// Beyond this distance [m] only a lower bound is reported (SolidClearance::beyond).
    double max_distance = 1.0;
    /// A closed convex obstacle mesh (every built-in shape) is measured as one convex volume,
    /// the hull of its vertices: one GJK per solid instead of one per candidate triangle (the
    /// same distance: the mesh bounds that volume). false: every obstacle by BVH candidates.
    bool convex_hulls = true;
    /// Throws std::invalid_argument unless max_distance is finite and > 0.
    void validate() const;
  };

  /// Throws std::invalid_argument on an obstacle with an empty or non-finite mesh, or bad
  /// options; std::runtime_error if Embree fails.
  explicit TrueClearance(const Scene& scene, Options options);
  explicit TrueClearance(const Scene& scene) : TrueClearance(scene, Options{}) {}
  ~TrueClearance();
  TrueClearance(TrueClearance&&) noexcept;
  TrueClearance& operator=(TrueClearance&&) noexcept;

  /// The clearance of each solid (in W) at time t [s], into `out` (resized to solids.size();
  /// nothing is allocated once out and the per-thread scratch buffers have grown). Throws
  /// std::invalid_argument on a non-finite t.
  void query(std::span<const geometry::ConvexSolid> solids_W, double t,
             std::vector<SolidClearance>& out) const;
  std::vector<SolidClearance> query(std::span<const geometry::ConvexSolid> solids_W,
                                    double t) const;

  /// As query(), but only the least distance over the solids is sure to be exact: solids are
  /// searched nearest AABB first, each with the running least as its cut-off, so any other solid
  /// may come back `beyond` with `distance` a lower bound (the cut-off then in effect). Floor
  /// distances are exact for all. Returns the index of the solid with the least distance, or -1
  /// when every solid is beyond max_distance. What a per-cycle minimum needs, at a fraction of
  /// the cost.
  int query_least(std::span<const geometry::ConvexSolid> solids_W, double t,
                  std::vector<SolidClearance>& out) const;

  /// The same answer by brute force, for cross-checks and as the benchmarks' peer: every triangle
  /// of every obstacle measured, no BVH, no pruning, parity by an exact double-precision ray
  /// count over all triangles. max_distance applies as in query().
  std::vector<SolidClearance> query_brute_force(std::span<const geometry::ConvexSolid> solids_W,
                                                double t) const;

  int obstacle_count() const;
  /// Obstacles measured as convex volumes (closed convex meshes, when options.convex_hulls).
  int convex_obstacle_count() const;
  int triangle_count() const;
  const Options& options() const;

 private:
  int run(std::span<const geometry::ConvexSolid> solids_W, double t,
          std::vector<SolidClearance>& out, bool least) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Exact signed height of a solid's lowest point above z = 0 in its frame, and that point.
double floor_distance(const geometry::ConvexSolid& solid_W, Eigen::Vector3d* p_W = nullptr);

}  // namespace hurdle::datasets
