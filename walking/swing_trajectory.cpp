#include "walking/swing_trajectory.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <Eigen/LU>

#include "geometry/check.hpp"

namespace hurdle::walking {

namespace {

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument(what); }

// Quintic on u in [0, 1] from the values, scaled velocities (V = v h) and scaled accelerations
// (A = a h^2) at both ends: coefficients of u^0..u^5.
Eigen::Matrix<double, 1, 6> hermite5(double p0, double V0, double A0, double p1, double V1,
                                     double A1) {
  const double d = p1 - p0;
  Eigen::Matrix<double, 1, 6> c;
  c << p0, V0, 0.5 * A0, 10 * d - 6 * V0 - 4 * V1 - 1.5 * A0 + 0.5 * A1,
      -15 * d + 8 * V0 + 7 * V1 + 1.5 * A0 - A1, 6 * d - 3 * V0 - 3 * V1 - 0.5 * A0 + 0.5 * A1;
  return c;
}

// Third and fourth time derivatives at both ends of a segment of length h: (j0, s0, j1, s1).
Eigen::Vector4d end_jerks(const Eigen::Matrix<double, 1, 6>& c, double h) {
  const double h3 = h * h * h, h4 = h3 * h;
  return {6 * c(3) / h3, 24 * c(4) / h4, (6 * c(3) + 24 * c(4) + 60 * c(5)) / h3,
          (24 * c(4) + 120 * c(5)) / h4};
}

// True if every Bernstein coefficient of the quintic minus `floor` is >= 0, which proves the
// polynomial stays >= floor on [0, 1].
bool bernstein_above(const Eigen::Matrix<double, 1, 6>& c, double floor) {
  static constexpr double kBinom[6][6] = {{1, 0, 0, 0, 0, 0}, {1, 1, 0, 0, 0, 0},
                                          {1, 2, 1, 0, 0, 0}, {1, 3, 3, 1, 0, 0},
                                          {1, 4, 6, 4, 1, 0}, {1, 5, 10, 10, 5, 1}};
  for (int i = 0; i <= 5; ++i) {
    double b = -floor;
    for (int k = 0; k <= i; ++k) b += kBinom[i][k] / kBinom[5][k] * c(k);
    if (b < -1e-12) return false;
  }
  return true;
}

double wrap_angle(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

}  // namespace

void SwingSupportPoints::validate(double floor_z) const {
  if (!std::isfinite(duration) || duration <= 0.0) {
    std::ostringstream s;
    s << "SwingSupportPoints: duration must be finite and > 0 s, got " << duration;
    fail(s.str());
  }
  if (s.size() != w.size() || s.size() < 2 || s.size() > 16) {
    std::ostringstream m;
    m << "SwingSupportPoints: expected 2..16 times and as many poses, got " << s.size()
      << " times and " << w.size() << " poses";
    fail(m.str());
  }
  if (s.front() != 0.0 || s.back() != 1.0) {
    std::ostringstream m;
    m << "SwingSupportPoints: times must run from 0 (lift-off) to 1 (touch-down), got " << s.front()
      << " .. " << s.back();
    fail(m.str());
  }
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (i > 0 && !(s[i] > s[i - 1])) {
      std::ostringstream m;
      m << "SwingSupportPoints: times must increase strictly, got s[" << i - 1 << "] = " << s[i - 1]
        << ", s[" << i << "] = " << s[i];
      fail(m.str());
    }
    if (!w[i].allFinite()) {
      std::ostringstream m;
      m << "SwingSupportPoints: point " << i << " must be finite, got [" << w[i].transpose() << "]";
      fail(m.str());
    }
    if (w[i](2) < floor_z) {
      std::ostringstream m;
      m << "SwingSupportPoints: point " << i << " must be on or above the floor z = " << floor_z
        << " m, got z = " << w[i](2);
      fail(m.str());
    }
  }
}

void SwingShape::validate() const {
  using geometry::check_in_range;
  check_in_range("SwingShape", "s_lift", s_lift, 0.01, 0.98);
  check_in_range("SwingShape", "s_apex", s_apex, s_lift + 0.005, 0.99);
  check_in_range("SwingShape", "s_land", s_land, s_apex + 0.005, 0.99);
  check_in_range("SwingShape", "z_lift", z_lift, 0.0, 1.0);
  check_in_range("SwingShape", "x_lift", x_lift, 0.0, 0.5);
}

SwingSupportPoints make_swing_points(const Vector6d& from, const Vector6d& to, double step_height,
                                     double duration, const SwingShape& shape) {
  shape.validate();
  geometry::check_in_range("make_swing_points", "step_height [m]", step_height, 0.0, 10.0);
  if (!from.allFinite() || !to.allFinite()) {
    std::ostringstream m;
    m << "make_swing_points: poses must be finite, got [" << from.transpose() << "] and ["
      << to.transpose() << "]";
    fail(m.str());
  }
  Vector6d target = to;
  for (int k = 3; k < 6; ++k) target(k) = from(k) + wrap_angle(to(k) - from(k));
  const double top = std::max(from(2), to(2)) + step_height;
  SwingSupportPoints p;
  p.duration = duration;
  p.s = {0.0, shape.s_lift, shape.s_apex, shape.s_land, 1.0};
  auto at = [&](double progress, double z) {
    Vector6d w = from + progress * (target - from);
    w(2) = z;
    return w;
  };
  p.w = {from, at(shape.x_lift, from(2) + shape.z_lift * (top - from(2))), at(0.5, top),
         at(1.0 - shape.x_lift, target(2) + shape.z_lift * (top - target(2))), target};
  p.validate(std::min(from(2), to(2)));
  return p;
}

SwingTrajectory::SwingTrajectory(SwingSupportPoints points, double floor_z)
    : points_(std::move(points)), floor_z_(floor_z) {
  points_.validate(floor_z);
  const int m = static_cast<int>(points_.s.size()) - 1;  // segments
  t_.resize(m + 1);
  for (int i = 0; i <= m; ++i) t_[i] = points_.s[i] * points_.duration;
  coeff_.assign(m, Eigen::Matrix<double, 6, 6>::Zero());

  auto build = [&](const Eigen::VectorXd& y, const Eigen::VectorXd& v, const Eigen::VectorXd& a,
                   int seg) {
    const double h = t_[seg + 1] - t_[seg];
    return hermite5(y(seg), v(seg) * h, a(seg) * h * h, y(seg + 1), v(seg + 1) * h,
                    a(seg + 1) * h * h);
  };

  // First choice, the smoothest: interior velocities and accelerations that make the third and
  // fourth derivatives continuous too (a quintic spline at rest at both ends). The conditions are
  // linear in the unknowns and the same for all six coordinates: assemble the matrix column by
  // column from unit unknowns and factor it once.
  const int n = 2 * (m - 1);
  auto unpack = [&](const Eigen::VectorXd& z, Eigen::VectorXd* v, Eigen::VectorXd* a) {
    v->setZero(m + 1);
    a->setZero(m + 1);
    for (int i = 1; i < m; ++i) {
      (*v)(i) = z(2 * (i - 1));
      (*a)(i) = z(2 * (i - 1) + 1);
    }
  };
  auto residual = [&](const Eigen::VectorXd& y, const Eigen::VectorXd& z) {
    Eigen::VectorXd v, a, r(n);
    unpack(z, &v, &a);
    for (int k = 1; k < m; ++k) {
      const Eigen::Vector4d left = end_jerks(build(y, v, a, k - 1), t_[k] - t_[k - 1]);
      const Eigen::Vector4d right = end_jerks(build(y, v, a, k), t_[k + 1] - t_[k]);
      r(2 * (k - 1)) = left(2) - right(0);
      r(2 * (k - 1) + 1) = left(3) - right(1);
    }
    return r;
  };
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  if (n > 0) {
    Eigen::MatrixXd M(n, n);
    const Eigen::VectorXd zero_y = Eigen::VectorXd::Zero(m + 1);
    for (int j = 0; j < n; ++j) M.col(j) = residual(zero_y, Eigen::VectorXd::Unit(n, j));
    lu.compute(M);
  }

  for (int c = 0; c < 6; ++c) {
    Eigen::VectorXd y(m + 1), v, a;
    for (int i = 0; i <= m; ++i) y(i) = points_.w[i](c);
    const double span = y.maxCoeff() - y.minCoeff();
    unpack(n > 0 ? Eigen::VectorXd(lu.solve(-residual(y, Eigen::VectorXd::Zero(n))))
                 : Eigen::VectorXd(),
           &v, &a);
    // The spline may swing well past its points when they change abruptly (a flat, raised top):
    // accept it only if no segment leaves the range of its two end values by more than 5 % of
    // the coordinate's span (checked on 32 samples per segment).
    bool smooth = v.allFinite() && a.allFinite();
    for (int seg = 0; seg < m && smooth; ++seg) {
      const Eigen::Matrix<double, 1, 6> q = build(y, v, a, seg);
      const double lo = std::min(y(seg), y(seg + 1)) - 0.05 * span;
      const double hi = std::max(y(seg), y(seg + 1)) + 0.05 * span;
      for (int i = 1; i < 32 && smooth; ++i) {
        const double u = i / 32.0;
        const double val = q(0) + u * (q(1) + u * (q(2) + u * (q(3) + u * (q(4) + u * q(5)))));
        smooth = val >= lo && val <= hi;
      }
    }
    if (!smooth) {
      // Shape-preserving: the PCHIP weighted harmonic mean of the neighbouring secant slopes,
      // zero where they change sign (an extremum such as the apex), and the second derivative of
      // the parabola through the three neighbouring points. Both segments of a point share them,
      // so velocity and acceleration stay continuous.
      v.setZero(m + 1);
      a.setZero(m + 1);
      for (int i = 1; i < m; ++i) {
        const double hl = t_[i] - t_[i - 1], hr = t_[i + 1] - t_[i];
        const double sl = (y(i) - y(i - 1)) / hl, sr = (y(i + 1) - y(i)) / hr;
        if (sl * sr > 0.0) {
          const double w1 = 2.0 * hr + hl, w2 = hr + 2.0 * hl;
          v(i) = (w1 + w2) / (w1 / sl + w2 / sr);
        }
        a(i) = 2.0 * (sr - sl) / (hl + hr);
      }
      if (c == 2) z_shape_preserving_ = true;
    }
    bool ok = v.allFinite() && a.allFinite();
    if (ok && c == 2) {
      for (int seg = 0; seg < m && ok; ++seg) ok = bernstein_above(build(y, v, a, seg), floor_z);
      if (!ok) z_fallback_ = true;
    }
    if (!ok) {
      v.setZero();  // rest-to-rest segments: monotone between the points
      a.setZero();
    }
    for (int seg = 0; seg < m; ++seg) coeff_[seg].row(c) = build(y, v, a, seg);
  }
}

void SwingTrajectory::evaluate(double tau, Vector6d* w, Vector6d* dw, Vector6d* ddw) const {
  if (coeff_.empty()) {
    if (w) w->setZero();
    if (dw) dw->setZero();
    if (ddw) ddw->setZero();
    return;
  }
  tau = std::clamp(tau, 0.0, points_.duration);
  std::size_t seg = 0;
  while (seg + 1 < coeff_.size() && tau > t_[seg + 1]) ++seg;
  const double h = t_[seg + 1] - t_[seg];
  const double u = std::clamp((tau - t_[seg]) / h, 0.0, 1.0);
  const Eigen::Matrix<double, 6, 6>& c = coeff_[seg];
  const double u2 = u * u, u3 = u2 * u, u4 = u3 * u, u5 = u4 * u;
  if (w) {
    *w = c.col(0) + c.col(1) * u + c.col(2) * u2 + c.col(3) * u3 + c.col(4) * u4 + c.col(5) * u5;
    (*w)(2) = std::max((*w)(2), floor_z_);  // rounding (1e-17) where z touches the floor
  }
  if (dw) {
    *dw =
        (c.col(1) + 2 * c.col(2) * u + 3 * c.col(3) * u2 + 4 * c.col(4) * u3 + 5 * c.col(5) * u4) /
        h;
  }
  if (ddw) {
    *ddw = (2 * c.col(2) + 6 * c.col(3) * u + 12 * c.col(4) * u2 + 20 * c.col(5) * u3) / (h * h);
  }
}

}  // namespace hurdle::walking
