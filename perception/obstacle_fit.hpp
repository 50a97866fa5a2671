#pragma once

/// @file
/// One recipe from an obstacle's points to its SSVs and its gravity-aligned box, shared by the
/// detector (each frame's clusters), the tracker (refits of merged views) and the accuracy
/// study's baseline, so that all three use the same points, margin and overlap.

#include <span>
#include <vector>

#include <Eigen/Core>

#include "geometry/bounding_box.hpp"
#include "geometry/ssv.hpp"
#include "perception/floor_plane.hpp"

namespace hurdle::perception {

/// How points become SSVs.
enum class FitMethod {
  kHurdle,        ///< fit_ssvs(): point, line, triangle, slab and sets; least volume wins
  kTumHeuristic,  ///< fit_tum_heuristic(): lepp3's PCA choice, as a baseline
};

struct FitOptions {
  double margin = 0.01;  ///< [m] the least noise margin of the SSVs
  /// Depth noise sigma / z^2 [1/m] of the sensor (Kinect: 1.425e-3); the margin is at least three
  /// sigma at the obstacle's farthest measured point. 0: the fixed margin only.
  double noise_sigma_per_z2 = 1.425e-3;
  /// [m] measured points lower than this above the floor are also fitted at their foot on the
  /// floor (the detector's floor cut plus its band)
  double foot_band = 0.05;
  /// [m] the parts of a set share the points within cluster_tolerance + 2 % of the range of the
  /// cut: the spacing of a cluster's neighbours
  double cluster_tolerance = 0.03;
  int max_ssvs = 3;  ///< 1-3 SSVs per obstacle (a slab counts two)
  bool slab = true;  ///< the slab candidate: a rectangle of two triangle-SSVs (fit_ssvs)
  FitMethod method = FitMethod::kHurdle;
  /// Fit the unseen points too (what the frame may hide). Off only to measure what the measured
  /// points alone give; the box never holds them.
  bool include_unseen = true;
  /// The candidates compete on their SSVs' volume plus box_weight times the volume of the
  /// SSVs' box aligned with W's axes: SSTA decides on the SSVs' extent along and across the
  /// walk (W's x and y: too deep, too high, where the feet stand), so a round SSV whose box
  /// overshoots the obstacle's by far, or a slab turned against the walk, loses to one that
  /// hugs it. 0: the least SSV volume alone.
  double box_weight = 1.0;
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// What one obstacle's fit takes, in W.
struct ObstaclePoints {
  std::span<const Eigen::Vector3d> measured;  ///< the cluster's points (of one or merged views)
  std::span<const Eigen::Vector3d> strip;     ///< the strip under the floor cut at its foot
  std::span<const Eigen::Vector3d> unseen;    ///< what the frame may hide: in the SSVs only
  /// [m] the largest distance of a measured point from the camera that measured it: sets the
  /// noise margin and the overlap of sets.
  double range = 0.0;
};

struct ObstacleFit {
  std::vector<geometry::Ssv> ssvs;  ///< enclose every point of the fit plus `margin`
  const char* kind = "";            ///< the chosen candidate's kind (SsvCandidate::kind)
  double volume = 0.0;              ///< [m^3] of the SSVs (SsvCandidate::volume)
  /// Of the measured points, their feet and the strip (not the unseen points).
  geometry::GravityAlignedBox box;
  double margin = 0.0;   ///< [m] used
  double overlap = 0.0;  ///< [m] used
  int fitted_points = 0;
};

/// The noise margin at `range` [m]: max(margin, 3 sigma(range)).
double fit_margin(double range, const FitOptions& options);

/// The obstacle's SSVs and box: the measured points, the feet on the floor of those lower than
/// options.foot_band, the strip and (options.include_unseen) the unseen points, fitted by
/// options.method with fit_margin(points.range) and the overlap of a cluster's neighbours. The box
/// holds the measured points, their feet and the strip. Throws std::invalid_argument without a
/// measured point, on non-finite input or invalid options.
ObstacleFit fit_obstacle(const ObstaclePoints& points, const FloorPlane& floor,
                         const FitOptions& options);

}  // namespace hurdle::perception
