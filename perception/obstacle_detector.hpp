#pragma once

/// @file
/// From one depth frame to obstacles: the floor found and removed, what stands on it clustered,
/// each cluster fitted with SSVs and a gravity-aligned box. PCL stays inside the .cpp.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "datasets/frame.hpp"
#include "geometry/bounding_box.hpp"
#include "geometry/ssv.hpp"
#include "perception/floor_plane.hpp"
#include "perception/obstacle_fit.hpp"

namespace hurdle::perception {

/// One obstacle of one frame, in the detector's world frame.
struct DetectedObstacle {
  int points = 0;  ///< cluster points (at the detector's stride)
  /// [m] the farthest cluster point's distance from the camera (sets the fit's noise margin)
  double range = 0.0;
  /// Enclose every cluster point, the lowest ones' feet on the floor, the strip and the unseen
  /// points.
  std::vector<geometry::Ssv> ssvs;
  /// the chosen fit: "point", "line", "triangle", "slab", "2 SSVs", "3 SSVs"
  const char* kind = "";
  double volume = 0.0;  ///< of the SSVs [m^3]
  /// Of the points (and feet): height above the floor, width, depth, yaw for step planning.
  geometry::GravityAlignedBox box;
  std::vector<Eigen::Vector3d> cloud;  ///< the cluster's points (kept if Options::keep_clouds)
  /// The strip under the floor cut at its foot: the pixels walked, their feet and the steps
  /// extended to the floor (kept if Options::keep_clouds). Kept apart from the cloud because
  /// near the floor it holds floor noise too, which merged views would pile up.
  std::vector<Eigen::Vector3d> strip;
  /// What the frame may hide of the obstacle: points along the rays of the sensor's dropouts
  /// next to it (DetectorOptions::dropout_reach) and behind its side contours
  /// (DetectorOptions::shadow_side_contours). Enclosed by the SSVs but not in the box, which
  /// measures what was seen (kept if Options::keep_clouds).
  std::vector<Eigen::Vector3d> unseen;
};

/// What a frame saw through: per pixel of the detector's grid the optical depth it measured,
/// 0 where it measured nothing usable (a dropout, an invalid or mixed pixel, beyond the range).
/// The space between the camera and a measurement is empty, so later frames can carve what an
/// earlier one could only guess (ObstacleTracker: the unseen points of static tracks).
struct SeenDepth {
  Eigen::Isometry3d X_CW = Eigen::Isometry3d::Identity();  ///< W to the camera frame
  int width = 0, height = 0;                               ///< of the grid
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;           ///< the grid's intrinsics [px]
  std::vector<float> z;                                    ///< width x height, row-major [m]
  bool empty() const { return z.empty(); }
  /// True if the frame saw past p: p projects inside the grid, and each of the 2 x 2 grid
  /// pixels around its projection measured a depth beyond p's by more than max(min_margin,
  /// 3 sigma), sigma = noise_sigma_per_z2 z^2 at that depth. Next to a silhouette or a dropout,
  /// or behind what the frame measured, false.
  bool sees_past(const Eigen::Vector3d& p_W, double min_margin, double noise_sigma_per_z2) const;
  /// True if the frame saw the floor past p: p projects inside the grid, and each of the 2 x 2
  /// grid pixels around its projection measured a point on `floor` (lower above it than
  /// max(5 mm, 3 sigma) below p's own height above it, and below floor_band), so that its ray
  /// passed p and reached the floor. Near the floor sees_past cannot tell: the floor behind a
  /// point 2 cm above it lies about as far along the ray as the depth noise.
  bool sees_floor_past(const Eigen::Vector3d& p_W, const FloorPlane& floor, double floor_band,
                       double noise_sigma_per_z2) const;
  /// True if the frame looked at p: p projects inside the grid and each of the 2 x 2 grid pixels
  /// around its projection measured a depth, none nearer than p's by more than max(min_margin,
  /// 3 sigma). Out of view, behind something nearer or in a dropout, false.
  bool sees(const Eigen::Vector3d& p_W, double min_margin, double noise_sigma_per_z2) const;
};

struct FrameObstacles {
  double timestamp = 0.0;
  FloorPlane floor;
  std::vector<DetectedObstacle> obstacles;
  /// The world frame W of the results: the frame's X_WC where known; otherwise a frame fixed to
  /// the detected floor (z up along its normal, origin below the camera, x along the camera's
  /// view), or the camera frame itself when no floor is seen either.
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  bool pose_known = false;
  int valid_points = 0;  ///< valid pixels sampled
  std::string note;      ///< why a frame gave nothing, or what was degraded (max_fit_points)
  /// The grid's depths, kept with the clouds (DetectorOptions::keep_clouds) when the pose is
  /// known; empty otherwise.
  SeenDepth seen;
};

struct DetectorOptions {
  int stride = 2;                 ///< use every stride-th pixel in u and v
  double max_range = 6.0;         ///< [m] farther points are ignored
  double floor_threshold = 0.02;  ///< [m] inlier distance of RANSAC and the refinement
  int floor_iterations = 200;     ///< RANSAC's most hypotheses
  double floor_max_tilt_deg = 15.0;  ///< with a known pose: floor normal within this of +z
  int floor_min_inliers = 300;       ///< fewer inliers among the sampled grid points: no floor
  /// RANSAC on at most 8192 grid points, then least squares on every 2nd valid grid point's
  /// inliers repeated until the plane settles: on the Kinect model's frames within 0.3 mm and
  /// 0.02 degrees of the true floor where RANSAC's own refinement is up to 5 mm and 0.23
  /// degrees off, and about 1 ms faster per VGA frame. Off by default: the closed loop's dropout
  /// fill and carving were tuned on the biased floor and lose scenes with it (docs/perception.md).
  bool refine_floor = false;
  double min_height = 0.02;         ///< [m] points lower above the floor are floor (carpet, noise)
  double cluster_tolerance = 0.03;  ///< [m] neighbours closer join, plus 2 % of their depth
  /// Mixed ("flying") pixels at depth jumps are dropped: grid points whose opposite neighbours
  /// are one nearer and one farther by more than this fraction of their depth (and at least
  /// cluster_tolerance). 0: kept.
  double mixed_pixel_jump = 0.02;
  int min_points = 30;                ///< smaller clusters are noise
  double min_obstacle_height = 0.03;  ///< [m] lower clusters do not matter
  double margin = 0.01;               ///< [m] noise margin of the SSV fits
  /// Depth noise sigma / z^2 [1/m] of the sensor (Kinect: 1.425e-3); the fit margin is at least
  /// three sigma at the cluster's farthest point. 0: the fixed margin only.
  double noise_sigma_per_z2 = 1.425e-3;
  /// [m] points up to this above the floor cut are also fitted at their foot on the floor
  double floor_band = 0.03;
  /// Up to this many SSVs per obstacle (1-3): sets after splitting the cluster (fit_ssvs).
  int max_ssvs = 3;
  /// The slab candidate (two triangle-SSVs over a flat obstacle's rectangle; fit_ssvs).
  bool slab = true;
  /// Dropouts next to an obstacle (pixels without depth, as a structured-light sensor gives on
  /// faces seen at grazing angles) up to this many grid steps away are filled: the stretch of
  /// their rays below the obstacle's top and above the floor is fitted too. 0: off.
  int dropout_reach = 16;
  /// [m] a filled stretch starts no nearer to the camera along the floor than the obstacle's
  /// nearest measured point less this: a face that drops out is one the camera sees edge-on,
  /// running away from the faces it does measure.
  double dropout_near_slack = 0.02;
  /// The shadows of the left and right contours: behind them the camera may look along a face
  /// edge-on that no pixel samples; the contour pixels' rays are fitted on to the floor. Off by
  /// default: it encloses such faces (the accuracy study: every visible sample with noise off)
  /// at almost three times the volume, and it fills concave outlines (an L) so that sets of
  /// SSVs no longer pay.
  bool shadow_side_contours = false;
  /// [m] offsets along the camera's x axis of the viewpoints that must see a point for it to
  /// have depth, besides the camera: a structured-light projector (Kinect v1: 7.5 cm, on the
  /// camera's +x side, so an object's shadow falls on its left in the image; kinect_shadows()),
  /// and for depth registered to a colour camera the depth camera as well
  /// (kinect_registered_shadows()). A dropout ray whose floor point the cluster hides from one
  /// of them is the cluster's shadow, not the cluster, and is not filled. Empty: no shadow test.
  std::vector<double> shadow_baselines = kinect_shadows();
  /// The Kinect v1's projector, 7.5 cm along the depth camera's +x.
  static std::vector<double> kinect_shadows() { return {0.075}; }
  /// Depth registered to the Kinect v1's colour camera (which sits between the two, 2.5 cm from
  /// the depth camera): the projector at +5 cm and the depth camera at -2.5 cm.
  static std::vector<double> kinect_registered_shadows() { return {0.05, -0.025}; }
  /// [m] longer stretches of unseen rays (dropouts, shadows) are not filled: such rays look
  /// over the obstacle far into the room.
  double unseen_max_length = 1.0;
  bool keep_clouds = false;
  /// Bounded time on any frame (a wall filling the view is one cluster of every pixel): a
  /// cluster with more points than this (measured, strip and unseen together) is fitted on the
  /// centres of the cubic cells it occupies, fit_cell wide (doubled until at most this many),
  /// with the margin grown by half a cell's diagonal so that every point stays inside; the
  /// frame's note says so.
  int max_fit_points = 20000;
  double fit_cell = 0.01;  ///< [m]
  /// The fitting recipe's options (fit_obstacle) from these: margin, noise, the foot band
  /// (min_height + floor_band), cluster_tolerance and max_ssvs.
  FitOptions fit_options() const;
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// Detects obstacles frame by frame, reusing its buffers.
class ObstacleDetector {
 public:
  explicit ObstacleDetector(const DetectorOptions& options = {});
  ~ObstacleDetector();
  ObstacleDetector(ObstacleDetector&&) noexcept;
  ObstacleDetector& operator=(ObstacleDetector&&) noexcept;

  /// Throws std::invalid_argument on invalid intrinsics or a depth image of another size; bad
  /// depth values (NaN, inf, negative) are invalid pixels.
  FrameObstacles detect(const datasets::Frame& frame);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hurdle::perception
