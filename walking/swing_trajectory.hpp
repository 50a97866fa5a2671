#pragma once

/// @file
/// Swing foot trajectories: six coordinates of the sole frame, each a piecewise quintic through
/// supporting points, at rest (zero velocity and acceleration) at lift-off and touch-down.

#include <vector>

#include <Eigen/Core>

namespace hurdle::walking {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Supporting points of one swing. SSTA edits these (raise z over an obstacle, shift y) and
/// rebuilds the trajectory. Coordinates w = (x, y, z, roll, pitch, yaw) of the sole frame F in W
/// [m, rad], with R_WF = Rz(yaw) Ry(pitch) Rx(roll).
struct SwingSupportPoints {
  double duration = 0.8;  ///< swing (single-support) time [s]
  std::vector<double>
      s;  ///< normalised times: s[0] = 0 (lift-off) < ... < s.back() = 1 (touch-down)
  std::vector<Vector6d> w;  ///< the sole frame at each s (same size as s)
  /// Throws std::invalid_argument unless duration > 0, 2 <= size <= 16, s strictly increasing
  /// from 0 to 1, every value finite and every z >= floor_z.
  void validate(double floor_z = 0.0) const;
};

/// Where the default supporting points go, as fractions of the swing.
struct SwingShape {
  double s_lift = 0.15;   ///< first interior point (foot mostly rising)
  double s_apex = 0.50;   ///< apex
  double s_land = 0.85;   ///< last interior point (foot mostly descending)
  double z_lift = 0.3;    ///< height at s_lift and s_land, as a fraction of the step height
  double x_lift = 0.05;   ///< horizontal progress at s_lift (and 1 - x_lift at s_land), fraction
  void validate() const;  ///< throws std::invalid_argument
};

/// Default supporting points from lift-off pose `from` to touch-down pose `to`: interior points at
/// the shape's fractions, apex `step_height` [m] above the higher of the two, orientation
/// interpolated (the yaw along the shorter way). Throws std::invalid_argument on bad values.
SwingSupportPoints make_swing_points(const Vector6d& from, const Vector6d& to, double step_height,
                                     double duration, const SwingShape& shape = {});

/// The piecewise quintic through the supporting points, at rest at both ends, with continuous
/// velocity and acceleration at the interior points. Per coordinate: a quintic spline whose third
/// and fourth derivatives are continuous too, unless it strays more than 5 % of the coordinate's
/// span beyond a segment's end values (as for a flat raised top); then shape-preserving
/// interior derivatives (PCHIP velocities, zero at an extremum such as the apex; three-point
/// accelerations). If z could still dip below the floor (tested exactly on each segment's
/// Bernstein coefficients) it uses rest-to-rest quintics between its points, monotone per segment,
/// so z never goes below the lower of a segment's two points.
class SwingTrajectory {
 public:
  SwingTrajectory() = default;
  /// Validates the points and builds the polynomials (allocates; not for the control cycle).
  explicit SwingTrajectory(SwingSupportPoints points, double floor_z = 0.0);

  const SwingSupportPoints& points() const { return points_; }
  double duration() const { return points_.duration; }
  /// True when z uses the shape-preserving derivatives (see the class comment).
  bool z_shape_preserving() const { return z_shape_preserving_; }
  /// True when z fell back to rest-to-rest segments (see the class comment).
  bool z_fallback() const { return z_fallback_; }

  /// Position, velocity and acceleration of the six coordinates at time tau [s] since lift-off,
  /// clamped to [0, duration]. Any output may be null.
  void evaluate(double tau, Vector6d* w, Vector6d* dw, Vector6d* ddw) const;

 private:
  SwingSupportPoints points_;
  std::vector<Eigen::Matrix<double, 6, 6>>
      coeff_;              // per segment: row = coordinate, col = power of u
  std::vector<double> t_;  // knot times [s]
  double floor_z_ = 0.0;
  bool z_shape_preserving_ = false;
  bool z_fallback_ = false;
};

}  // namespace hurdle::walking
