#include "perception/ssv_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Min_sphere_of_spheres_d.h>
#include <CGAL/Min_sphere_of_spheres_d_traits_3.h>
#include <CGAL/linear_least_squares_fitting_3.h>
#include <Eigen/Eigenvalues>

#include "geometry/bounding_box.hpp"

namespace hurdle::perception {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;

std::vector<K::Point_3> to_cgal(std::span<const Vector3d> points) {
  std::vector<K::Point_3> out;
  out.reserve(points.size());
  for (const auto& p : points) out.emplace_back(p.x(), p.y(), p.z());
  return out;
}

SsvCandidate single(const char* kind, const geometry::Ssv& s) { return {kind, {s}, ssv_volume(s)}; }

// The minimal enclosing sphere of `points` (CGAL Min_sphere_of_spheres_d), solved on a subset:
// every k-th point first, then again with every point the last sphere left outside added,
// until none is outside. The sphere of a subset that encloses every point is the minimal one of
// all of them (the subset's is no larger than the whole set's, and it encloses the whole set),
// so the result is exact (to the 1e-9 m within which a point counts as inside; the radius is
// then the largest distance, so every point is enclosed); a cloud of thousands of points takes a
// few passes over them instead of the solver's work on all.
SsvCandidate fit_point(std::span<const Vector3d> points, double margin) {
  using Traits = CGAL::Min_sphere_of_spheres_d_traits_3<K, double>;
  using Sphere = Traits::Sphere;
  constexpr std::size_t kFirst = 128;
  const std::size_t stride = std::max<std::size_t>(1, points.size() / kFirst);
  std::vector<Sphere> spheres;
  spheres.reserve(points.size() / stride + 64);
  std::vector<char> used(points.size(), 0);
  for (std::size_t i = 0; i < points.size(); i += stride) {
    spheres.emplace_back(K::Point_3(points[i].x(), points[i].y(), points[i].z()), 0.0);
    used[i] = 1;
  }
  Vector3d c = Vector3d::Zero();
  double r = 0.0;
  for (;;) {
    CGAL::Min_sphere_of_spheres_d<Traits> ms(spheres.begin(), spheres.end());
    auto it = ms.center_cartesian_begin();
    for (int i = 0; i < 3; ++i, ++it) c[i] = *it;
    r = ms.radius();
    // Outside by more than rounding: added. Within it, the largest distance below covers it.
    const double reach2 = std::pow(r + 1e-9 * (1.0 + r), 2);
    std::size_t added = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (used[i] || (points[i] - c).squaredNorm() <= reach2) continue;
      spheres.emplace_back(K::Point_3(points[i].x(), points[i].y(), points[i].z()), 0.0);
      used[i] = 1;
      ++added;
    }
    if (added == 0) break;
  }
  // The solver's radius is exact up to rounding; take the largest distance to be sure.
  double r2 = 0.0;
  for (const auto& p : points) r2 = std::max(r2, (p - c).squaredNorm());
  return single("point", geometry::Ssv::point(c, std::sqrt(r2) + margin));
}

SsvCandidate fit_line(std::span<const Vector3d> points, const std::vector<K::Point_3>& cgal,
                      double margin) {
  K::Line_3 line;
  CGAL::linear_least_squares_fitting_3(cgal.begin(), cgal.end(), line, CGAL::Dimension_tag<0>());
  const K::Point_3 o = line.point();
  const K::Vector_3 dv = line.to_vector();
  Vector3d origin(o.x(), o.y(), o.z()), axis(dv.x(), dv.y(), dv.z());
  if (!(axis.norm() > 0.0) || !axis.allFinite()) axis = Vector3d::UnitZ();
  axis.normalize();
  double r2 = 0.0;
  for (const auto& p : points) {
    const Vector3d d = p - origin;
    r2 = std::max(r2, (d - axis * axis.dot(d)).squaredNorm());
  }
  double r = std::sqrt(r2);
  // Ends pulled in: a point at axial t and distance rho stays `margin` inside while the end is
  // within sqrt(r_core^2 - rho^2) of t, r_core the largest distance from the axis.
  const double r_core = r;
  r += margin;
  double t0 = std::numeric_limits<double>::infinity(), t1 = -t0;
  for (const auto& p : points) {
    const Vector3d d = p - origin;
    const double t = axis.dot(d);
    const double rho2 = (d - axis * t).squaredNorm();
    const double reach = std::sqrt(std::max(0.0, r_core * r_core - rho2));
    t0 = std::min(t0, t + reach);
    t1 = std::max(t1, t - reach);
  }
  if (t0 > t1) t0 = t1 = 0.5 * (t0 + t1);
  return single("line", geometry::Ssv::line(origin + axis * t0, origin + axis * t1, r));
}

double cross2(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Intersection of lines p + s u and q + t v; false if (nearly) parallel.
bool intersect(const Vector2d& p, const Vector2d& u, const Vector2d& q, const Vector2d& v,
               Vector2d* x) {
  const double den = cross2(u, v);
  if (std::abs(den) <= 1e-12 * u.norm() * v.norm()) return false;
  *x = p + u * (cross2(q - p, v) / den);
  return true;
}

// Supporting lines of the convex polygon `hull` (counter-clockwise), in angular order, each as
// a point and a direction with the hull on its left: the hull's own edges when it is small,
// else the tangents at 48 evenly spaced directions.
struct Line2 {
  Vector2d p, u;
};
std::vector<Line2> supporting_lines(const std::vector<Vector2d>& hull) {
  std::vector<Line2> lines;
  const std::size_t n = hull.size();
  if (n <= 16) {
    for (std::size_t i = 0; i < n; ++i) lines.push_back({hull[i], hull[(i + 1) % n] - hull[i]});
    return lines;
  }
  constexpr int kDirections = 48;
  for (int k = 0; k < kDirections; ++k) {
    const double a = 2.0 * M_PI * k / kDirections;
    const Vector2d m(std::cos(a), std::sin(a));  // outward normal
    std::size_t best = 0;
    for (std::size_t i = 1; i < n; ++i) {
      if (m.dot(hull[i]) > m.dot(hull[best])) best = i;
    }
    lines.push_back({hull[best], Vector2d(-m.y(), m.x())});
  }
  return lines;
}

// The least-area triangle bounded by three of the supporting lines: each half-plane contains
// the hull, so a bounded intersection is a triangle enclosing it. It is bounded only if the
// three directions turn by less than half a turn from each to the next (cyclically); as the
// lines come in angular order, that limits j to less than half a turn after i, and k to more
// than half a turn after i but less than one after j.
bool enclosing_triangle(const std::vector<Vector2d>& hull, Vector2d tri[3]) {
  if (hull.size() < 3) return false;
  const std::vector<Line2> lines = supporting_lines(hull);
  const std::size_t n = lines.size();
  // Every pair's intersection once (the search meets each pair in many triples).
  std::vector<Vector2d> cross(n * n);
  std::vector<char> meets(n * n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      if (i != j)
        meets[i * n + j] =
            intersect(lines[i].p, lines[i].u, lines[j].p, lines[j].u, &cross[i * n + j]);
    }
  }
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    const Line2& li = lines[i];
    for (std::size_t j = i + 1; j < n; ++j) {
      const Line2& lj = lines[j];
      if (!(cross2(li.u, lj.u) > 0.0)) break;  // half a turn or more after i
      if (!meets[i * n + j]) continue;
      const Vector2d& a = cross[i * n + j];
      for (std::size_t k = j + 1; k < n; ++k) {
        const Line2& lk = lines[k];
        if (!(cross2(lj.u, lk.u) > 0.0)) break;     // half a turn or more after j
        if (!(cross2(lk.u, li.u) > 0.0)) continue;  // not yet half a turn after i
        if (!meets[j * n + k] || !meets[k * n + i]) continue;
        const Vector2d& b = cross[j * n + k];
        const Vector2d& c = cross[k * n + i];
        const double area = 0.5 * cross2(b - a, c - a);
        if (!(area > 0.0) || area >= best) continue;
        // Bounded with the hull inside: every vertex on the inner side of the opposite line.
        const double tol = 1e-12 * (1.0 + area);
        if (cross2(li.u, b - li.p) < -tol || cross2(lj.u, c - lj.p) < -tol ||
            cross2(lk.u, a - lk.p) < -tol) {
          continue;
        }
        best = area;
        tri[0] = a;
        tri[1] = b;
        tri[2] = c;
      }
    }
  }
  return std::isfinite(best);
}

SsvCandidate fit_triangle(std::span<const Vector3d> points, const std::vector<K::Point_3>& cgal,
                          double margin) {
  K::Plane_3 plane;
  CGAL::linear_least_squares_fitting_3(cgal.begin(), cgal.end(), plane, CGAL::Dimension_tag<0>());
  const K::Vector_3 nv = plane.orthogonal_vector();
  Vector3d n(nv.x(), nv.y(), nv.z());
  if (!(n.norm() > 0.0) || !n.allFinite()) n = Vector3d::UnitZ();
  n.normalize();
  const K::Point_3 po = plane.point();
  const Vector3d origin(po.x(), po.y(), po.z());
  const Vector3d u = n.unitOrthogonal(), v = n.cross(u);
  double r = 0.0;
  std::vector<Vector2d> flat;
  flat.reserve(points.size());
  for (const auto& p : points) {
    const Vector3d d = p - origin;
    r = std::max(r, std::abs(n.dot(d)));
    flat.emplace_back(u.dot(d), v.dot(d));
  }
  const std::vector<Vector2d> hull = geometry::convex_hull_2d(std::move(flat));
  Vector2d tri[3];
  if (!enclosing_triangle(hull, tri)) {
    if (hull.size() >= 3) {
      // A hull the search gives up on (a regular grid's rectangle, with parallel sides): the
      // right triangle over its bounding rectangle's corner, twice as long in each axis,
      // encloses the rectangle and so the hull.
      Vector2d lo = hull.front(), hi = hull.front();
      for (const Vector2d& h : hull) {
        lo = lo.cwiseMin(h);
        hi = hi.cwiseMax(h);
      }
      tri[0] = lo;
      tri[1] = Vector2d(lo.x() + 2.0 * (hi.x() - lo.x()), lo.y());
      tri[2] = Vector2d(lo.x(), lo.y() + 2.0 * (hi.y() - lo.y()));
    } else {
      // Collinear or coincident projections: the hull is their two ends (or one point), and
      // the triangle degenerates to that segment.
      const Vector2d a = hull.empty() ? Vector2d::Zero() : hull.front();
      const Vector2d b = hull.empty() ? Vector2d::Zero() : hull.back();
      tri[0] = a;
      tri[1] = b;
      tri[2] = b;
    }
  }
  auto lift = [&](const Vector2d& q) { return Vector3d(origin + u * q.x() + v * q.y()); };
  return single("triangle",
                geometry::Ssv::triangle(lift(tri[0]), lift(tri[1]), lift(tri[2]), r + margin));
}

// A slab: a rectangle (two triangle-SSVs of one radius) perpendicular to one axis of the points'
// gravity-aligned box about `up`, at the middle of their extent along it. A point at distance
// d_k from the rectangle's plane and d_h beside the rectangle (in its plane) is covered by the
// radius sqrt(d_h^2 + d_k^2) + margin: pulling an edge in shrinks the core's area and perimeter
// and may grow the radius; the insets of least volume (Steiner's formula of the rectangle's SSV,
// exact for the union of the two triangles) are chosen among 0-2 times the half thickness, all
// four edges alike and then, on the best axis, each edge on its own, on at most kSearch of the
// points, and the radius then taken over all of them.
// With `along` (non-zero, not along `up`), the rectangle's first horizontal axis is `along`
// projected on the plane across `up` instead.
SsvCandidate fit_slab(std::span<const Vector3d> points, double margin, const Vector3d& up_in,
                      const Vector3d& along = Vector3d::Zero()) {
  const Vector3d up = up_in.normalized();
  const Vector3d a = up.unitOrthogonal(), b = up.cross(a);
  const Vector3d along_flat = along - along.dot(up) * up;
  const bool given = along_flat.norm() > 1e-9 * std::max(1.0, along.norm());
  std::vector<Vector2d> hull;
  if (!given) {
    std::vector<Vector2d> flat;
    flat.reserve(points.size());
    for (const auto& p : points) flat.emplace_back(a.dot(p), b.dot(p));
    hull = geometry::convex_hull_2d(std::move(flat));
  }
  // The footprint's least-area rectangle has a side along an edge of its hull.
  Vector2d dir(1.0, 0.0);
  double best_area = std::numeric_limits<double>::infinity();
  const std::size_t edges = hull.size() > 2 ? hull.size() : hull.size() == 2 ? 1 : 0;
  for (std::size_t i = 0; i < edges; ++i) {
    const auto& p = hull[i];
    const auto& q = hull[(i + 1) % hull.size()];
    Vector2d e(q.x() - p.x(), q.y() - p.y());
    if (!(e.norm() > 0.0)) continue;
    e.normalize();
    double lo0 = std::numeric_limits<double>::infinity(), hi0 = -lo0, lo1 = lo0, hi1 = -lo0;
    for (const auto& h : hull) {
      const double s0 = e.x() * h.x() + e.y() * h.y(), s1 = -e.y() * h.x() + e.x() * h.y();
      lo0 = std::min(lo0, s0);
      hi0 = std::max(hi0, s0);
      lo1 = std::min(lo1, s1);
      hi1 = std::max(hi1, s1);
    }
    const double area = (hi0 - lo0) * (hi1 - lo1);
    if (area < best_area) {
      best_area = area;
      dir = e;
    }
  }
  if (given) dir = Vector2d(a.dot(along_flat), b.dot(along_flat)).normalized();
  Eigen::Matrix3d R;  // columns: the box's axes
  R.col(0) = a * dir.x() + b * dir.y();
  R.col(1) = up.cross(R.col(0));
  R.col(2) = up;
  std::vector<Vector3d> q(points.size());
  Vector3d lo = Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::size_t i = 0; i < points.size(); ++i) {
    q[i] = R.transpose() * points[i];
    lo = lo.cwiseMin(q[i]);
    hi = hi.cwiseMax(q[i]);
  }
  constexpr std::size_t kSearch = 2048;
  const std::size_t stride = (q.size() + kSearch - 1) / kSearch;
  // The search's points (every stride-th) cut to their octant maxima about the box's centre
  // (exact for the radius, see octant_maxima); the final radius is taken over all points.
  const Vector3d centre = 0.5 * (lo + hi);
  const std::vector<Vector3d> searched = octant_maxima(q, centre, stride);
  // The largest distance of `pts` from the rectangle perpendicular to axis k at the middle, its
  // edges pulled in from the box's: e = {i low, i high, j low, j high}.
  using Insets = std::array<double, 4>;
  auto reach = [&](int k, const Insets& e, const std::vector<Vector3d>& pts) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    const double mid = 0.5 * (lo[k] + hi[k]);
    double r2 = 0.0;
    for (const Vector3d& p : pts) {
      const double di = std::max({0.0, lo[i] + e[0] - p[i], p[i] - (hi[i] - e[1])});
      const double dj = std::max({0.0, lo[j] + e[2] - p[j], p[j] - (hi[j] - e[3])});
      const double dk = p[k] - mid;
      r2 = std::max(r2, di * di + dj * dj + dk * dk);
    }
    return std::sqrt(r2);
  };
  auto volume = [&](int k, const Insets& e, double r) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    const double wi = std::max(0.0, hi[i] - lo[i] - e[0] - e[1]);
    const double wj = std::max(0.0, hi[j] - lo[j] - e[2] - e[3]);
    return 2.0 * wi * wj * r + M_PI * (wi + wj) * r * r + 4.0 / 3.0 * M_PI * r * r * r;
  };
  // Per axis k the best inset of all four edges alike; then, on the best axis, of each edge on
  // its own (a thin upright board's top edge pulled in by about its half thickness keeps the
  // radius and ends the SSV near the board's top; its bottom edge and long sides gain nothing
  // from it).
  int best_k = 2;
  Insets best_e{};
  double best_volume = std::numeric_limits<double>::infinity();
  constexpr double kInsets[] = {0.0, 0.125, 0.25, 0.375, 0.5, 0.75, 1.0, 1.5, 2.0};
  auto consider = [&](int k, Insets e) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    // No edge pulled in past the middle of its side.
    const double ci = 0.5 * (hi[i] - lo[i]), cj = 0.5 * (hi[j] - lo[j]);
    e = {std::min(e[0], ci), std::min(e[1], ci), std::min(e[2], cj), std::min(e[3], cj)};
    const double v = volume(k, e, reach(k, e, searched) + margin);
    if (v < best_volume) {
      best_volume = v;
      best_k = k;
      best_e = e;
    }
  };
  for (int k = 0; k < 3; ++k) {
    const double half = 0.5 * (hi[k] - lo[k]);
    for (const double f : kInsets) consider(k, {f * half, f * half, f * half, f * half});
  }
  {
    const int k = best_k;
    const double half = 0.5 * (hi[k] - lo[k]);
    for (int n = 0; n < 4; ++n) {
      const Insets start = best_e;
      for (const double f : kInsets) {
        Insets e = start;
        e[n] = f * half;
        consider(k, e);
      }
    }
  }
  const int k = best_k, i = (k + 1) % 3, j = (k + 2) % 3;
  const Insets& e = best_e;
  const double r = reach(k, e, q) + margin;
  auto corner = [&](double ci, double cj) {
    Vector3d c;
    c[i] = ci;
    c[j] = cj;
    c[k] = 0.5 * (lo[k] + hi[k]);
    return Vector3d(R * c);
  };
  const Vector3d c00 = corner(lo[i] + e[0], lo[j] + e[2]), c10 = corner(hi[i] - e[1], lo[j] + e[2]),
                 c11 = corner(hi[i] - e[1], hi[j] - e[3]), c01 = corner(lo[i] + e[0], hi[j] - e[3]);
  SsvCandidate out;
  out.kind = "slab";
  out.ssvs = {geometry::Ssv::triangle(c00, c10, c11, r), geometry::Ssv::triangle(c00, c11, c01, r)};
  // The union of the two triangles' SSVs is the rectangle's SSV: Steiner's formula with the
  // rectangle's own sides.
  const double wi = (c10 - c00).norm(), wj = (c01 - c00).norm();
  out.volume = 2.0 * wi * wj * r + M_PI * (wi + wj) * r * r + 4.0 / 3.0 * M_PI * r * r * r;
  return out;
}

SsvCandidate best_single(std::span<const Vector3d> points, double margin) {
  SsvCandidate best = fit_point(points, margin);
  if (points.size() < 2) return best;
  const auto cgal = to_cgal(points);
  SsvCandidate line = fit_line(points, cgal, margin);
  if (line.volume < best.volume) best = std::move(line);
  if (points.size() < 3) return best;
  SsvCandidate tri = fit_triangle(points, cgal, margin);
  if (tri.volume < best.volume) best = std::move(tri);
  return best;
}

// A plane cutting a point set in two: points with axis . (p - origin) <= t on side 0.
struct Cut {
  Vector3d origin = Vector3d::Zero(), axis = Vector3d::UnitX();
  double t = 0.0;
};

// The two parts of `points` at `cut`; both take the points within `overlap` of it, so that the
// surface between neighbouring points on either side lies inside one convex SSV.
void split_at(std::span<const Vector3d> points, const Cut& cut, double overlap,
              std::vector<Vector3d> part[2]) {
  part[0].clear();
  part[1].clear();
  for (const auto& p : points) {
    const double t = cut.axis.dot(p - cut.origin);
    if (t <= cut.t + overlap) part[0].push_back(p);
    if (t >= cut.t - overlap) part[1].push_back(p);
  }
}

// Two parts of a point set at a cut, each with its best single SSV.
struct Split {
  Cut cut;
  std::vector<Vector3d> part[2];
  SsvCandidate fit[2];
  double volume = std::numeric_limits<double>::infinity();
};

// The least-volume split of `points` into two across their principal axis (the eigenvector of
// the largest eigenvalue of their covariance) at a third, half or two thirds of the points.
// False if there are too few points for two parts.
constexpr std::size_t kMinPart = 4;
bool best_split(std::span<const Vector3d> points, double margin, double overlap, Split* out) {
  if (points.size() < 2 * kMinPart) return false;
  Vector3d mean = Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Cut cut;
  cut.origin = mean;
  cut.axis = eig.eigenvectors().col(2);  // eigenvalues ascend
  std::vector<double> t(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) t[i] = cut.axis.dot(points[i] - mean);
  std::sort(t.begin(), t.end());
  bool any = false;
  Split s;
  for (const double q : {1.0 / 3.0, 0.5, 2.0 / 3.0}) {
    const std::size_t k = std::clamp(static_cast<std::size_t>(q * static_cast<double>(t.size())),
                                     kMinPart, t.size() - kMinPart);
    cut.t = 0.5 * (t[k - 1] + t[k]);
    s.cut = cut;
    split_at(points, cut, overlap, s.part);
    s.fit[0] = best_single(s.part[0], margin);
    s.fit[1] = best_single(s.part[1], margin);
    s.volume = s.fit[0].volume + s.fit[1].volume;
    if (s.volume < out->volume) {
      std::swap(*out, s);
      any = true;
    }
  }
  return any;
}

// Every `stride`-th point: where the cuts of a set are chosen when the points are many.
std::vector<Vector3d> every(std::span<const Vector3d> points, std::size_t stride) {
  std::vector<Vector3d> out;
  out.reserve(points.size() / stride + 1);
  for (std::size_t i = 0; i < points.size(); i += stride) out.push_back(points[i]);
  return out;
}

SsvCandidate set_of(const char* kind, std::initializer_list<const SsvCandidate*> members) {
  SsvCandidate c;
  c.kind = kind;
  for (const SsvCandidate* m : members) {
    c.ssvs.insert(c.ssvs.end(), m->ssvs.begin(), m->ssvs.end());
    c.volume += m->volume;  // the sum: an upper bound of the union's volume
  }
  return c;
}

}  // namespace

// The slab's radius search runs on these (see the header).
std::vector<Vector3d> octant_maxima(std::span<const Vector3d> q, const Vector3d& c,
                                    std::size_t step) {
  struct Far {
    double x, y, z;  // |q - c|
    std::size_t n;
  };
  std::array<std::vector<Far>, 8> octants;
  for (std::size_t n = 0; n < q.size(); n += step) {
    const Vector3d d = q[n] - c;
    const int o = (d.x() < 0.0) | (d.y() < 0.0) << 1 | (d.z() < 0.0) << 2;
    octants[static_cast<std::size_t>(o)].push_back(
        {std::abs(d.x()), std::abs(d.y()), std::abs(d.z()), n});
  }
  std::vector<Vector3d> out;
  std::map<double, double> stair;  // of the points so far: y -> z, z falling as y rises
  for (auto& points : octants) {
    // Farthest along x first: each point meets only points at least as far along x (of ties,
    // one that a later tie dominates may be kept: a superset of the maxima is as exact).
    std::sort(points.begin(), points.end(), [](const Far& a, const Far& b) { return a.x > b.x; });
    stair.clear();
    for (const Far& a : points) {
      const auto at = stair.lower_bound(a.y);
      if (at != stair.end() && at->second >= a.z) continue;  // dominated
      out.push_back(q[a.n]);
      // Drop the steps it dominates: y up to a.y with z up to a.z (just below `at`).
      auto it = stair.upper_bound(a.y);
      while (it != stair.begin()) {
        auto before = std::prev(it);
        if (before->second > a.z) break;
        it = stair.erase(before);
      }
      stair[a.y] = a.z;
    }
  }
  return out;
}

double ssv_volume(const geometry::Ssv& s) {
  const double r = s.radius();
  double area = 0.0, perimeter = 0.0;
  if (s.type() == geometry::SsvType::kLine) perimeter = 2.0 * (s.vertex(1) - s.vertex(0)).norm();
  if (s.type() == geometry::SsvType::kTriangle) {
    area = 0.5 * (s.vertex(1) - s.vertex(0)).cross(s.vertex(2) - s.vertex(0)).norm();
    perimeter = (s.vertex(1) - s.vertex(0)).norm() + (s.vertex(2) - s.vertex(1)).norm() +
                (s.vertex(0) - s.vertex(2)).norm();
  }
  return 2.0 * area * r + M_PI / 2.0 * perimeter * r * r + 4.0 / 3.0 * M_PI * r * r * r;
}

SsvFit fit_ssvs(std::span<const Vector3d> points, double margin, int max_ssvs, double overlap,
                const Vector3d& up, bool prune_sets) {
  if (max_ssvs < 1 || max_ssvs > 3) {
    throw std::invalid_argument("fit_ssvs: max_ssvs must be 1, 2 or 3, got " +
                                std::to_string(max_ssvs));
  }
  if (!std::isfinite(overlap) || overlap < 0.0) {
    std::ostringstream s;
    s << "fit_ssvs: overlap must be finite and >= 0 m, got " << overlap;
    throw std::invalid_argument(s.str());
  }
  if (!std::isfinite(margin) || margin < 0.0) {
    std::ostringstream s;
    s << "fit_ssvs: margin must be finite and >= 0 m, got " << margin;
    throw std::invalid_argument(s.str());
  }
  if (!up.allFinite()) throw std::invalid_argument("fit_ssvs: up must be finite");
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      throw std::invalid_argument("fit_ssvs: point " + std::to_string(i) + " is not finite");
    }
  }
  SsvFit fit;
  if (points.empty()) return fit;
  // Least volume, an extra SSV having to earn its place: a candidate with more SSVs wins only
  // below kSsvSetGain times the volume of the best with fewer (each SSV adds pairs to every
  // collision check, and a split that saves a few percent only follows the noise).
  auto beats = [&](std::size_t ssvs, double volume) {
    if (fit.chosen < 0) return true;
    const SsvCandidate& best = fit.candidates[static_cast<std::size_t>(fit.chosen)];
    const double factor = ssvs > best.ssvs.size() ? kSsvSetGain : 1.0;
    return volume < factor * best.volume;
  };
  auto offer = [&](SsvCandidate c) {
    const bool wins = beats(c.ssvs.size(), c.volume);
    fit.candidates.push_back(std::move(c));
    if (wins) fit.chosen = static_cast<int>(fit.candidates.size() - 1);
  };
  offer(fit_point(points, margin));
  if (points.size() >= 2) {
    const auto cgal = to_cgal(points);
    offer(fit_line(points, cgal, margin));
    if (points.size() >= 3) offer(fit_triangle(points, cgal, margin));
    if (points.size() >= 3 && max_ssvs >= 2 && up.norm() > 0.0) {
      offer(fit_slab(points, margin, up));
      // Also the slab whose rectangle lies along W's x and y (across `up`): a round or square
      // footprint's least-area rectangle may take any yaw, and its corners then reach out
      // along and across the walk, which SSTA judges (fit_obstacle's box term).
      const Vector3d u = up.normalized();
      const Vector3d along = Vector3d::UnitX() - u.x() * u;
      if (along.norm() > 1e-6) offer(fit_slab(points, margin, up, along));
    }
  }
  // Sets: the best split in two, then the better of splitting either part again. The cuts are
  // chosen on at most kSearchPoints of the points (every k-th), and the parts of all points at
  // those cuts are fitted, so every point is enclosed. A set whose fit on the search points
  // already loses by kPruneSlack is not fitted on all of them: more points to enclose make the
  // SSVs no smaller (exactly so for the search's spheres, about so for the least-squares cores).
  constexpr std::size_t kSearchPoints = 256;
  // The search's estimate runs low by up to 10 % on the 400 random sets of the fit test
  // (a split of fewer points turns its cores): a set is skipped only when it loses by more.
  constexpr double kPruneSlack = 1.25;
  const std::size_t stride = (points.size() + kSearchPoints - 1) / kSearchPoints;
  const std::vector<Vector3d> sample = stride > 1 ? every(points, stride) : std::vector<Vector3d>();
  const std::span<const Vector3d> search = stride > 1 ? std::span<const Vector3d>(sample) : points;
  Split two;
  if (max_ssvs >= 2 && best_split(search, margin, overlap, &two)) {
    const std::size_t two_ssvs = two.fit[0].ssvs.size() + two.fit[1].ssvs.size();
    std::vector<Vector3d> part[2];
    SsvCandidate fit2[2];
    split_at(points, two.cut, overlap, part);
    // A set's members are fitted one by one, and the set given up (pruned) as soon as their sum
    // can no longer win: volumes only add.
    bool have[2] = {false, false};
    if (!part[0].empty() && !part[1].empty() &&
        (!prune_sets || beats(two_ssvs, two.volume / kPruneSlack))) {
      fit2[0] = best_single(part[0], margin);
      have[0] = true;
      if (!prune_sets || beats(two_ssvs, fit2[0].volume)) {
        fit2[1] = best_single(part[1], margin);
        have[1] = true;
        offer(set_of("2 SSVs", {&fit2[0], &fit2[1]}));
      }
    }
    // Three: split the part whose further split saves more (judged on the search points).
    int which = -1;
    Split sub, best_sub;
    for (int i = 0; max_ssvs >= 3 && !part[0].empty() && !part[1].empty() && i < 2; ++i) {
      sub = Split();
      if (!best_split(two.part[i], margin, overlap, &sub)) continue;
      if (which < 0 ||
          two.fit[1 - i].volume + sub.volume < two.fit[1 - which].volume + best_sub.volume) {
        which = i;
        std::swap(best_sub, sub);
      }
    }
    if (which >= 0 &&
        (!prune_sets || beats(3, (two.fit[1 - which].volume + best_sub.volume) / kPruneSlack))) {
      const int kept = 1 - which;
      if (!have[kept]) fit2[kept] = best_single(part[kept], margin);
      std::vector<Vector3d> sub_part[2];
      split_at(part[which], best_sub.cut, overlap, sub_part);
      if (!sub_part[0].empty() && !sub_part[1].empty() &&
          (!prune_sets || beats(3, fit2[kept].volume))) {
        const SsvCandidate a = best_single(sub_part[0], margin);
        if (!prune_sets || beats(3, fit2[kept].volume + a.volume)) {
          const SsvCandidate b = best_single(sub_part[1], margin);
          offer(set_of("3 SSVs", {&fit2[kept], &a, &b}));
        }
      }
    }
  }
  return fit;
}

}  // namespace hurdle::perception
