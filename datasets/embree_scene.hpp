#pragma once

/// @file
/// Embree 3 ray casting over a scene's true meshes: synthetic depth frames and ground-truth
/// distance queries. Embree stays inside the .cpp (pimpl).

#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "datasets/frame.hpp"
#include "datasets/scene.hpp"
#include "geometry/ssv.hpp"

namespace hurdle::datasets {

/// The scene at one instant as Embree geometry: the floor (a square at z = 0) and every
/// obstacle mesh in W, built with RTC_SCENE_FLAG_ROBUST so that no ray slips through edges.
/// Hits are refined in double precision against the true triangles, so noise-free depths are
/// exact to about 1e-9 m. Thread-compatible: const methods may run concurrently.
class EmbreeScene {
 public:
  /// Throws std::runtime_error if Embree fails, std::invalid_argument on an empty mesh.
  explicit EmbreeScene(const Scene& scene, double time = 0.0);
  ~EmbreeScene();
  EmbreeScene(EmbreeScene&&) noexcept;
  EmbreeScene& operator=(EmbreeScene&&) noexcept;

  /// Label of floor pixels in render(); obstacle pixels carry their obstacle id, misses kMiss.
  /// The floor is the plane z = 0 within the scene's floor_half_extent, hit analytically.
  static constexpr int kFloor = 0;
  static constexpr int kMiss = -1;

  /// Renders the z-depth [m] seen by a pinhole camera at X_WC (optical frame: z forward, x
  /// right, y down). Pixels that hit nothing are 0 (invalid). If `labels` is given it receives
  /// one label per pixel; if `cos_incidence` is given, the cosine of the angle between each
  /// pixel's ray and the surface normal (0 for misses). Casts 4x4 tiles as 16-ray packets.
  /// Throws on invalid intrinsics.
  DepthImage render(const Intrinsics& K, const Eigen::Isometry3d& X_WC,
                    std::vector<int>* labels = nullptr,
                    std::vector<float>* cos_incidence = nullptr) const;

  /// The first hit along a ray from p_W in direction d_W (any length) within max_t: the
  /// distance along the unit direction, or +inf. `label` receives the label.
  double cast(const Eigen::Vector3d& p_W, const Eigen::Vector3d& d_W, double max_t,
              int* label = nullptr) const;

  /// The obstacle surface point nearest to a query (the floor excluded).
  struct Closest {
    double distance = 0.0;  ///< signed [m]: negative inside a closed obstacle
    Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  ///< nearest surface point
    int obstacle_id = kMiss;                        ///< kMiss if the scene has no obstacles
  };
  /// Nearest obstacle surface point to p_W, by rtcPointQuery with an exact
  /// closest-point-on-triangle callback; the sign by ray parity against that obstacle.
  Closest closest_point(const Eigen::Vector3d& p_W) const;
  /// Signed distance of an SSV (in W) to the nearest obstacle: the core's distance to the
  /// surface (negative when the core's nearest point is inside) minus the radius.
  Closest closest_to_ssv(const geometry::Ssv& ssv_W) const;
  /// Least signed distance of a triangle mesh (in W, e.g. a robot link's true geometry) to the
  /// obstacles: the minimum over its triangles as triangle-SSVs of radius 0.
  Closest closest_to_mesh(const geometry::TriangleMesh& mesh_W) const;

  /// Seeded, area-uniform samples on obstacle `id`'s surface, about `per_m2` per square metre
  /// (at least one per triangle). Throws std::out_of_range for an unknown id.
  std::vector<Eigen::Vector3d> surface_samples(int id, double per_m2, unsigned seed) const;
  /// The samples a camera at X_WC sees: inside the image and not occluded (first hit within
  /// `tolerance` [m] of the sample).
  std::vector<Eigen::Vector3d> visible(const std::vector<Eigen::Vector3d>& samples_W,
                                       const Intrinsics& K, const Eigen::Isometry3d& X_WC,
                                       double tolerance = 1e-4) const;

  int triangle_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hurdle::datasets
