#include "walking/preview_control.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "geometry/check.hpp"

namespace hurdle::walking {

namespace {

using Mat4 = Eigen::Matrix<long double, 4, 4>;
using Vec4 = Eigen::Matrix<long double, 4, 1>;

long double max_abs(const Mat4& m) { return m.cwiseAbs().maxCoeff(); }

}  // namespace

void PreviewOptions::validate() const {
  using geometry::check_in_range;
  const char* owner = "PreviewOptions";
  check_in_range(owner, "sample_time [s]", sample_time, 1e-5, 1.0);
  check_in_range(owner, "height [m]", height, 1e-3, 10.0);
  check_in_range(owner, "gravity [m/s^2]", gravity, 1e-3, 100.0);
  check_in_range(owner, "q_error", q_error, 1e-12, 1e12);
  check_in_range(owner, "q_state", q_state, 0.0, 1e12);
  check_in_range(owner, "r_input", r_input, 1e-15, 1e12);
  check_in_range(owner, "horizon [s]", horizon, sample_time, 60.0);
  if (horizon / sample_time > 100000.0) {
    std::ostringstream s;
    s << "PreviewOptions: horizon / sample_time must be at most 100000 samples, got "
      << horizon / sample_time;
    throw std::invalid_argument(s.str());
  }
}

int PreviewOptions::preview_samples() const {
  return static_cast<int>(std::lround(horizon / sample_time));
}

PreviewGains preview_gains(const PreviewOptions& o) {
  o.validate();
  const long double T = o.sample_time;
  const long double zg = static_cast<long double>(o.height) / o.gravity;

  // Cart-table model, zero-order hold on the jerk.
  Eigen::Matrix<long double, 3, 3> A;
  A << 1, T, T * T / 2, 0, 1, T, 0, 0, 1;
  Eigen::Matrix<long double, 3, 1> B(T * T * T / 6, T * T / 2, T);
  Eigen::Matrix<long double, 1, 3> C(1, 0, -zg);

  // Augmented system [e(k); dx(k)], e = C x - p_ref (Katayama): input du, output e.
  Mat4 At = Mat4::Zero();
  At(0, 0) = 1;
  At.block<1, 3>(0, 1) = C * A;
  At.block<3, 3>(1, 1) = A;
  Vec4 Bt;
  Bt(0) = (C * B)(0);
  Bt.tail<3>() = B;
  Mat4 Q = Mat4::Zero();
  Q(0, 0) = o.q_error;
  Q.block<3, 3>(1, 1).diagonal().setConstant(o.q_state);
  const long double R = o.r_input;

  // Structured doubling: A_k -> 0, H_k -> P quadratically for a stabilisable, detectable pair.
  Mat4 Ak = At, Gk = Bt * Bt.transpose() / R, Hk = Q;
  const Mat4 I = Mat4::Identity();
  int doublings = 0;
  bool converged = false;
  for (; doublings < 200; ++doublings) {
    const Mat4 W = (I + Gk * Hk).inverse();
    const Mat4 A1 = Ak * W * Ak;
    const Mat4 G1 = Gk + Ak * W * Gk * Ak.transpose();
    const Mat4 H1 = Hk + Ak.transpose() * Hk * W * Ak;
    if (!H1.allFinite() || !A1.allFinite() || !G1.allFinite()) break;
    const long double change = max_abs(H1 - Hk) / std::max(max_abs(H1), 1e-300L);
    Ak = A1;
    Gk = G1;
    Hk = 0.5L * (H1 + H1.transpose());
    if (change < 1e-15L && max_abs(Ak) < 1e-12L) {
      converged = true;
      ++doublings;
      break;
    }
  }
  const Mat4 P = Hk;
  const long double den = R + Bt.dot(P * Bt);
  const Eigen::Matrix<long double, 1, 4> K = (Bt.transpose() * P * At) / den;
  const Mat4 residual = At.transpose() * P * At - P -
                        At.transpose() * P * Bt * (Bt.transpose() * P * At) / den + Q;
  const long double rel = max_abs(residual) / std::max(max_abs(P), 1e-300L);
  const Mat4 Ac = At - Bt * K;
  // The closed loop must be stable.
  const double radius = P.allFinite() ? Eigen::Matrix4d(Ac.cast<double>()).eigenvalues().cwiseAbs().maxCoeff() : 2.0;
  // At 2 ms and cart heights above 1 m P is badly conditioned (entries spanning ~1e9): a relative
  // residual of 1e-8 is then rounding, so accept up to 1e-6; the stability check is the guard.
  if (!converged || !(rel < 1e-6L) || !(radius < 1.0)) {
    std::ostringstream s;
    s << "preview_gains: the Riccati equation did not converge to a stabilising solution for "
      << "T = " << o.sample_time << " s, zc = " << o.height << " m, Qe = " << o.q_error
      << ", Qx = " << o.q_state << ", R = " << o.r_input << " (residual " << static_cast<double>(rel)
      << " after " << doublings << " doublings, closed-loop spectral radius " << radius << ")";
    throw std::invalid_argument(s.str());
  }

  PreviewGains g;
  g.A = A.cast<double>();
  g.B = B.cast<double>();
  g.C = C.cast<double>();
  g.Gi = static_cast<double>(K(0));
  g.Gx = K.tail<3>().cast<double>();
  const int N = o.preview_samples();
  g.Gd.resize(N);
  g.Gd(0) = -g.Gi;
  Vec4 X = -Ac.transpose() * P * Vec4::UnitX();
  for (int j = 1; j < N; ++j) {
    g.Gd(j) = static_cast<double>(Bt.dot(X) / den);
    X = Ac.transpose() * X;
  }
  g.P = P.cast<double>();
  g.doublings = doublings;
  g.riccati_residual = static_cast<double>(rel);
  return g;
}

PreviewController::PreviewController(const PreviewGains& gains) : gains_(gains) {}

void PreviewController::reset(const Eigen::Vector2d& p0) {
  x_.setZero();
  x_.row(0) = p0.transpose();
  error_sum_.setZero();
}

void PreviewController::step(const Eigen::Vector2d& ref_now, const double* ref_x,
                             const double* ref_y) {
  const Eigen::Index n = gains_.Gd.size();
  const Eigen::RowVector2d p = gains_.C * x_;
  error_sum_ += p - ref_now.transpose();
  const double preview_x = gains_.Gd.dot(Eigen::Map<const Eigen::VectorXd>(ref_x, n));
  const double preview_y = gains_.Gd.dot(Eigen::Map<const Eigen::VectorXd>(ref_y, n));
  const Eigen::RowVector2d u =
      -gains_.Gi * error_sum_ - gains_.Gx * x_ - Eigen::RowVector2d(preview_x, preview_y);
  x_ = gains_.A * x_ + gains_.B * u;
}

}  // namespace hurdle::walking
