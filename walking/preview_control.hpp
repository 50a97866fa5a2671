#pragma once

/// @file
/// Kajita's preview control of the cart-table model (one horizontal axis, or two sharing the
/// gains): state x = [c, c', c''] of the cart (the centre of mass), input u = c''' (jerk), output
/// the table's ZMP p = c - (zc / g) c''. The gains are those of Katayama's preview servo: the
/// optimal controller of the system augmented with the integral of the ZMP error, whose control
/// law is
///
///   u(k) = -Gi sum_{i<=k} (p(i) - p_ref(i)) - Gx x(k) - sum_{j=1..N} Gd(j) p_ref(k + j).
///
/// Gd(j) is negative, so the preview sum, entering with a minus sign, pulls towards the future
/// reference.

#include <Eigen/Core>

namespace hurdle::walking {

/// Settings of the preview servo.
struct PreviewOptions {
  double sample_time = 0.002;  ///< T [s]: the 2 ms control cycle
  double height = 0.90;        ///< zc: height of the cart above the floor [m]
  double gravity = 9.81;       ///< g [m/s^2]
  double q_error = 1.0;        ///< Qe: weight of the integrated ZMP error
  double q_state = 0.0;        ///< Qx: weight of the state increments (times the identity)
  double r_input = 1e-6;       ///< R: weight of the jerk increments
  double horizon = 1.6;        ///< preview time [s]; N = round(horizon / T) samples
  /// Throws std::invalid_argument naming the setting, the expected range and the value.
  void validate() const;
  /// N, the number of preview samples.
  int preview_samples() const;
};

/// The discretised cart-table model and the preview gains.
struct PreviewGains {
  Eigen::Matrix3d A;  ///< x(k+1) = A x(k) + B u(k)
  Eigen::Vector3d B;
  Eigen::RowVector3d C;   ///< p(k) = C x(k)
  double Gi = 0.0;        ///< gain on the integrated ZMP error
  Eigen::RowVector3d Gx;  ///< state feedback gain
  Eigen::VectorXd Gd;     ///< preview gains: Gd[j - 1] = Gd(j), j = 1..N
  Eigen::Matrix4d P;      ///< solution of the discrete algebraic Riccati equation (augmented)
  int doublings = 0;      ///< iterations of the doubling algorithm to convergence
  double riccati_residual = 0.0;  ///< |Riccati residual| / |P| (max norm) of the returned P
};

/// Solves the Riccati equation of the augmented system (structured doubling, in long double,
/// to a relative change below 1e-15) and returns the gains. Throws std::invalid_argument on bad
/// settings or when no stabilising solution is found.
PreviewGains preview_gains(const PreviewOptions& options);

/// Preview servo for two axes (x and y) sharing one set of gains; allocation-free after
/// construction. The caller supplies the reference window (N samples) each step.
class PreviewController {
 public:
  explicit PreviewController(const PreviewGains& gains);
  /// Puts the cart at rest at p0 (both axes) with a zero error integral.
  void reset(const Eigen::Vector2d& p0);
  /// One cycle: `ref_now` = p_ref(k) (for the integral), `ref_x` / `ref_y` point to the N future
  /// samples p_ref(k+1..k+N). Advances the state to k + 1.
  void step(const Eigen::Vector2d& ref_now, const double* ref_x, const double* ref_y);
  /// State [c, c', c''] of the x (column 0) and y (column 1) axes at the current sample.
  const Eigen::Matrix<double, 3, 2>& state() const { return x_; }
  /// The integrated ZMP error at the current sample (what step() adds the next error to).
  const Eigen::RowVector2d& error_sum() const { return error_sum_; }
  /// Puts the servo back into a state it had (state() and error_sum() saved then), so that a
  /// changed reference can be followed on from that sample.
  void restore(const Eigen::Matrix<double, 3, 2>& x, const Eigen::RowVector2d& error_sum) {
    x_ = x;
    error_sum_ = error_sum;
  }
  /// Table ZMP of the current state.
  Eigen::Vector2d zmp() const { return (gains_.C * x_).transpose(); }
  int preview_samples() const { return static_cast<int>(gains_.Gd.size()); }

 private:
  PreviewGains gains_;
  Eigen::Matrix<double, 3, 2> x_ = Eigen::Matrix<double, 3, 2>::Zero();
  Eigen::RowVector2d error_sum_ = Eigen::RowVector2d::Zero();
};

}  // namespace hurdle::walking
