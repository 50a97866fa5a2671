#pragma once

/// @file
/// Obstacles tracked across frames in the world frame, sent on as environment updates that the
/// geometry module's CollisionEnvironment takes directly.

#include <cstdint>
#include <deque>
#include <memory>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>

#include "geometry/bounding_box.hpp"
#include "geometry/collision_environment.hpp"
#include "perception/obstacle_detector.hpp"

namespace hurdle::perception {

struct TrackedObstacle {
  geometry::ObstacleId id = 0;
  std::vector<geometry::Ssv> ssvs;  ///< in W
  const char* kind = "";            ///< of the fit (DetectedObstacle::kind)
  double volume = 0.0;              ///< [m^3] of the SSVs (DetectedObstacle::volume)
  geometry::GravityAlignedBox box;
  int points = 0;  ///< points of the merged views
  /// [m] the refits' margin range (DetectedObstacle::range): the newest view's while `fused`,
  /// the largest of the merged views' while they are a union of cells
  double range = 0.0;
  int hits = 0;            ///< frames it was seen in
  /// consecutive frames it was not detected while in view (FrameObstacles::seen looked at its
  /// box's centre: SeenDepth::sees; without depths, every frame)
  int misses = 0;
  bool confirmed = false;  ///< sent on (hits >= confirm_after)
  double last_seen = 0.0;  ///< [s]
  /// [s] since when the track has been static: its first sighting, or the last frame it moved
  /// (views from before say nothing of the space it now takes)
  double static_since = 0.0;
  /// [m/s] horizontal, from the last 15 detections: per W axis, the mean least-squares slope of
  /// the views' near and far extremes (2nd and 98th percentiles of the points), where the two
  /// agree (the extent changes by at most half that speed) and it exceeds three standard errors;
  /// otherwise zero. The centre of a partial view moves as the camera moves; its full extent
  /// then changes.
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  struct Sighting {
    double t = 0.0;          ///< [s]
    Eigen::Vector3d center;  ///< of the detected box, in W
    Eigen::Vector2d lo, hi;  ///< [m] the view's near and far W x and y (percentiles)
  };
  std::vector<Sighting> history;  ///< the last 15 detections
  /// The fused views (TrackerOptions::fuse): the zero crossings of the track's truncated signed
  /// distance grid; else the views merged as 1 cm cells. For refits.
  std::vector<Eigen::Vector3d> cloud;
  int views = 0;       ///< views fused since the track last moved
  bool fused = false;  ///< `cloud` is the fused surface (not yet the union of the views' cells)
  std::vector<Eigen::Vector3d> strip;  ///< the newest view's strip at the foot, for refits
  /// What the views could not see (DetectedObstacle::unseen): in the SSVs, not in the box. For a
  /// static track with TrackerOptions::carve_unseen the views' unseen points in 1 cm cells, less
  /// those a later view saw past (FrameObstacles::seen); else the newest view's. Either way a
  /// static track's new unseen points are also carved by the recent views since it became
  /// static (TrackerOptions::carve_views).
  std::vector<Eigen::Vector3d> unseen;
};

/// What changed in one frame, in the form CollisionEnvironment takes.
struct EnvironmentUpdate {
  double timestamp = 0.0;
  std::vector<TrackedObstacle> added;    ///< newly confirmed
  std::vector<TrackedObstacle> changed;  ///< confirmed and seen again
  std::vector<geometry::ObstacleId> removed;
  /// add_obstacle / update_obstacle / remove_obstacle on `env`.
  void apply(geometry::CollisionEnvironment& env) const;
};

struct TrackerOptions {
  double association_distance = 0.25;  ///< [m] between predicted and detected box centres (xy)
  int confirm_after = 2;               ///< hits before an obstacle is added
  int remove_after = 5;                ///< misses before it is removed
  /// [m] tracks this close (xy) to the camera's foot are kept while unseen: the head camera
  /// cannot see the feet.
  double keep_near_feet = 1.2;
  /// [m/s] faster tracks count as moving: replaced by each view (not merged), predicted while
  /// unseen, and not kept near the feet. Partial views at the image border fake up to 0.1 m/s.
  double moving_speed = 0.2;
  /// The fitting recipe of the refits of merged views: pass the detector's
  /// (DetectorOptions::fit_options()) so that both fit alike; the defaults are the same.
  FitOptions fit;
  int max_points = 20000;  ///< per track, after merging into 1 cm cells
  /// Keep what a static track's views could not see until a view sees past it (space carving:
  /// the space between the camera and what it measured is empty). A view from afar fills long
  /// stretches behind an obstacle that nearer views carve away; a view near it whose dropouts
  /// run into the image border fills nothing, yet the space it cannot see stays unknown.
  /// false (the default): the newest view's unseen points only, so a near view shrinks the
  /// model to the faces it measures (exp2's prism to its front face, 3 cm of its 9 cm depth).
  /// Not the default yet: the kept space makes models that SSTA finds too deep to overcome in
  /// one step (exp2's prism: the robot stops safely in front of it; the course at 10 Hz: also
  /// exp1's box, whose far views' unseen points are not carved before the robot must decide).
  bool carve_unseen = false;
  /// [m] a view sees past a point if it measured beyond it by more than this (and three sigma
  /// of the depth noise there; SeenDepth::sees_past)
  double carve_margin = 0.02;
  /// [m] > 0: a view also carves what lies on rays that reached the floor past it: measured
  /// points lower above the frame's floor than this (and than the carved point by three sigma
  /// of the depth noise; SeenDepth::sees_floor_past). Near the floor sees_past cannot carve:
  /// the floor lies about as far behind a point 2 cm above it as the depth noise, so the
  /// lowest unseen cells behind an obstacle stay. 0 (the default): off. Measured with 0.02
  /// (`hurdle eval --count 100 --seed 1 --perception`): 24 of 40 passable crossed instead of
  /// 22, 0 collided either way, but exp2 at 10 Hz then stops before the prism (too deep, 0.707
  /// m) where it passes without: the model's shape choice turns on the points carved.
  double carve_floor_band = 0.0;
  /// A static track's newest unseen points are kept only where none of the last carve_views
  /// frames since it became static (TrackedObstacle::static_since) saw past them (what one
  /// view's dropouts may hide, another view from elsewhere may have measured as empty: the
  /// unknown space is the intersection of the views'). Frames without a pose (empty
  /// FrameObstacles::seen) do not count. A count of frames: 1 s at 30 Hz, 3 s at 10 Hz; each
  /// keeps its grid's depths (77 kB at 320x240, 307 kB at 640x480, stride 2). 0: the newest
  /// view's unseen points as they come (the default). At most 300. The closed loop sets 30
  /// (ClosedLoopOptions::default_tracker_options): every frame's dropouts around a sphere's
  /// outline otherwise keep its model reaching into the path (perception suite seeds 36, 46).
  int carve_views = 0;
  /// Fuse the views of static tracks in a truncated signed distance grid (Curless and Levoy
  /// 1996, "A volumetric method for building complex models from range images"; KinectFusion's
  /// projective form): every view's points update the cells along their rays within the
  /// truncation, each weighted by 1 / sigma^2 of the depth noise at its range (fit's
  /// noise_sigma_per_z2), and the fused surface is the zero crossing of the weighted means, so
  /// noise and quantisation average out. false: the union of 1 cm cells (every view's noise
  /// kept).
  bool fuse = true;
  double fusion_cell = 0.01;  ///< [m] the grid's cell side
  /// Cells fused from fewer views than this (or all views so far, if fewer) are not surface;
  /// until the track has that many views its cloud is the union of its views' cells.
  int fusion_min_views = 3;
  /// Nor are cells fused from fewer than this fraction of the views fused so far: a surface the
  /// camera walks by stays in view for many frames, a noise tail's cells are updated now and then.
  double fusion_min_view_fraction = 0.1;
  /// A fused static track's newest unseen points are also dropped where the fused surface says
  /// they cannot be what the view missed: in front of it (the point's cell fused as free space,
  /// more than one cell side before the surface), or behind it along the point's own ray (the
  /// ray from the camera crosses the fused surface before it reaches the point: a sensor's
  /// dropout is a surface it did not measure, and this ray's surface is that crossing or
  /// nearer). Only the last 0.5 m of each ray before the point is looked at (points farther
  /// behind a surface are kept). A grazing face's dropouts otherwise fill the ray's whole
  /// stretch from the obstacle's top to the floor, in front of the face and behind it.
  bool carve_fused = true;
  void validate() const;
};

/// Associates each frame's obstacles with the tracks (nearest predicted centre, greedy), merges
/// the views of static obstacles and refits them (an obstacle seen from farther away gets
/// refined, not duplicated), follows moving ones, and applies hysteresis before adding and
/// removing. Needs the detector's clouds (DetectorOptions::keep_clouds) to merge views.
class ObstacleTracker {
 public:
  explicit ObstacleTracker(const TrackerOptions& options = {});
  EnvironmentUpdate update(const FrameObstacles& frame);
  const std::vector<TrackedObstacle>& tracks() const { return tracks_; }
  /// The confirmed tracks: the environment as sent on.
  std::vector<TrackedObstacle> environment() const;

 private:
  /// A track's truncated signed distance grid: per cell the weighted sum of signed distances
  /// [m], the sum of weights [1/m^2], the views that updated it and the last one that did.
  struct FusionCell {
    float sdf_weighted = 0.0f;
    float weight = 0.0f;
    int views = 0;
    int last_view = -1;
    Eigen::Vector3i index = Eigen::Vector3i::Zero();  ///< the cell's integer coordinates
  };
  using FusionGrid = std::unordered_map<std::int64_t, FusionCell>;
  void fuse_view(TrackedObstacle& t, const std::vector<Eigen::Vector3d>& points_W,
                 const Eigen::Vector3d& camera_W);

  /// Drops the unseen points of a fused track that its grid places in front of its surface or
  /// behind it along their rays from `camera_W` (carve_fused).
  void carve_by_fused_surface(std::vector<Eigen::Vector3d>& unseen, const TrackedObstacle& t,
                              const Eigen::Vector3d& camera_W) const;
  /// The weighted mean signed distance of a cell fused from at least `need` views (false: the
  /// cell is not fused, or not in the grid).
  static bool fused_value(const FusionCell& cell, int need, double& f);
  static bool fused_value(const FusionGrid& grid, const Eigen::Vector3i& cell, int need, double& f);
  /// The views a cell needs to count (fusion_min_views, fusion_min_view_fraction).
  int fusion_need(const TrackedObstacle& t) const;

  /// Drops the points that a recent view since `since` [s] saw past (carve_views).
  void carve_by_recent_views(std::vector<Eigen::Vector3d>& unseen, double since) const;

  TrackerOptions options_;
  /// The last carve_views frames' depths, with their timestamps.
  std::deque<std::pair<double, std::shared_ptr<const SeenDepth>>> recent_views_;
  std::vector<TrackedObstacle> tracks_;
  std::unordered_map<geometry::ObstacleId, FusionGrid> grids_;
  geometry::ObstacleId next_id_ = 1;
  double last_time_ = 0.0;
  bool started_ = false;
};

}  // namespace hurdle::perception
