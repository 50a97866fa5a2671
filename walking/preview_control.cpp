#include "walking/preview_control.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "geometry/check.hpp"

namespace hurdle::walking {

namespace {

// The preview sums sum_j Gd(j) p_ref(k + j) of both axes, the cost of a planning cycle (two
// 800-term dot products per sample and pass). AVX2 + FMA where the CPU has them (chosen once at
// run time; the build flags stay generic), four independent accumulators otherwise.
void preview_sums_generic(const double* g, const double* x, const double* y, int n, double* sx,
                          double* sy) {
  double ax[4] = {0, 0, 0, 0}, ay[4] = {0, 0, 0, 0};
  int j = 0;
  for (; j + 4 <= n; j += 4) {
    for (int i = 0; i < 4; ++i) {
      ax[i] += g[j + i] * x[j + i];
      ay[i] += g[j + i] * y[j + i];
    }
  }
  for (; j < n; ++j) {
    ax[0] += g[j] * x[j];
    ay[0] += g[j] * y[j];
  }
  *sx = (ax[0] + ax[1]) + (ax[2] + ax[3]);
  *sy = (ay[0] + ay[1]) + (ay[2] + ay[3]);
}

#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target("avx2,fma"))) void preview_sums_avx2(const double* g, const double* x,
                                                           const double* y, int n, double* sx,
                                                           double* sy) {
  __m256d ax0 = _mm256_setzero_pd(), ax1 = _mm256_setzero_pd();
  __m256d ay0 = _mm256_setzero_pd(), ay1 = _mm256_setzero_pd();
  int j = 0;
  for (; j + 8 <= n; j += 8) {
    const __m256d g0 = _mm256_loadu_pd(g + j), g1 = _mm256_loadu_pd(g + j + 4);
    ax0 = _mm256_fmadd_pd(g0, _mm256_loadu_pd(x + j), ax0);
    ax1 = _mm256_fmadd_pd(g1, _mm256_loadu_pd(x + j + 4), ax1);
    ay0 = _mm256_fmadd_pd(g0, _mm256_loadu_pd(y + j), ay0);
    ay1 = _mm256_fmadd_pd(g1, _mm256_loadu_pd(y + j + 4), ay1);
  }
  alignas(32) double bx[4], by[4];
  _mm256_store_pd(bx, _mm256_add_pd(ax0, ax1));
  _mm256_store_pd(by, _mm256_add_pd(ay0, ay1));
  double rx = (bx[0] + bx[1]) + (bx[2] + bx[3]), ry = (by[0] + by[1]) + (by[2] + by[3]);
  for (; j < n; ++j) {
    rx += g[j] * x[j];
    ry += g[j] * y[j];
  }
  *sx = rx;
  *sy = ry;
}

bool use_avx2() {
  static const bool yes = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return yes;
}
#endif

void preview_sums(const double* g, const double* x, const double* y, int n, double* sx,
                  double* sy) {
#if defined(__x86_64__) && defined(__GNUC__)
  if (use_avx2()) return preview_sums_avx2(g, x, y, n, sx, sy);
#endif
  preview_sums_generic(g, x, y, n, sx, sy);
}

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
  const Mat4 residual =
      At.transpose() * P * At - P - At.transpose() * P * Bt * (Bt.transpose() * P * At) / den + Q;
  const long double rel = max_abs(residual) / std::max(max_abs(P), 1e-300L);
  const Mat4 Ac = At - Bt * K;
  // The closed loop must be stable.
  const double radius =
      P.allFinite() ? Eigen::Matrix4d(Ac.cast<double>()).eigenvalues().cwiseAbs().maxCoeff() : 2.0;
  // At 2 ms and cart heights above 1 m P is badly conditioned (entries spanning ~1e9): a relative
  // residual of 1e-8 is then rounding, so accept up to 1e-6; the stability check is the guard.
  if (!converged || !(rel < 1e-6L) || !(radius < 1.0)) {
    std::ostringstream s;
    s << "preview_gains: the Riccati equation did not converge to a stabilising solution for "
      << "T = " << o.sample_time << " s, zc = " << o.height << " m, Qe = " << o.q_error
      << ", Qx = " << o.q_state << ", R = " << o.r_input << " (residual "
      << static_cast<double>(rel) << " after " << doublings
      << " doublings, closed-loop spectral radius " << radius << ")";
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
  double preview_x, preview_y;
  preview_sums(gains_.Gd.data(), ref_x, ref_y, static_cast<int>(n), &preview_x, &preview_y);
  const Eigen::RowVector2d u =
      -gains_.Gi * error_sum_ - gains_.Gx * x_ - Eigen::RowVector2d(preview_x, preview_y);
  x_ = gains_.A * x_ + gains_.B * u;
}

}  // namespace hurdle::walking
