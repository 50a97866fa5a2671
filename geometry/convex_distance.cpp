#include "geometry/convex_distance.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace hurdle::geometry {
namespace {

using Eigen::Vector3d;

std::string text(const Vector3d& v) {
  std::ostringstream s;
  s << '(' << v.x() << ", " << v.y() << ", " << v.z() << ')';
  return s.str();
}

void check_pose(const Eigen::Isometry3d& X, const char* what) {
  if (!X.matrix().allFinite()) {
    throw std::invalid_argument(std::string(what) +
                                ": expected a finite pose, got non-finite entries");
  }
}

// GJK on the Minkowski difference D = A - B. A simplex vertex keeps the support points of A and
// B it came from, so that the witnesses are the same barycentric combination as v.
struct Vertex {
  Vector3d w = Vector3d::Zero(), a = Vector3d::Zero(), b = Vector3d::Zero();
};

struct Simplex {
  std::array<Vertex, 4> v;
  std::array<double, 4> lambda{};
  int n = 0;
};

// Below this squared cross-product norm (relative to the edges' squared lengths) a triangle of
// the simplex counts as collinear, and a tetrahedron with a relative volume below it as flat.
constexpr double kDegenerate = 1e-20;

// Closest point to the origin on segment (p, q): keeps the supporting vertices.
void closest_segment(Simplex& s) {
  const Vector3d& p = s.v[0].w;
  const Vector3d& q = s.v[1].w;
  const Vector3d pq = q - p;
  const double len2 = pq.squaredNorm();
  const double t = len2 > 0.0 ? -p.dot(pq) / len2 : 0.0;
  if (t <= 0.0) {
    s.n = 1;
    s.lambda[0] = 1.0;
  } else if (t >= 1.0) {
    s.v[0] = s.v[1];
    s.n = 1;
    s.lambda[0] = 1.0;
  } else {
    s.lambda[0] = 1.0 - t;
    s.lambda[1] = t;
  }
}

// Closest point to the origin on the triangle of s.v[0..2], by Ericson's Voronoi-region walk
// (Real-Time Collision Detection, 2005, section 5.1.5) with p at the origin; keeps only the
// supporting vertices. Collinear triangles reduce to the best of their edges.
void closest_triangle(Simplex& s) {
  const Vector3d a = s.v[0].w, b = s.v[1].w, c = s.v[2].w;
  const Vector3d ab = b - a, ac = c - a;
  const double scale = ab.squaredNorm() * ac.squaredNorm();
  if (ab.cross(ac).squaredNorm() <= kDegenerate * scale) {
    Simplex best;
    double best_d = std::numeric_limits<double>::infinity();
    for (const auto& [i, j] : {std::pair{0, 1}, std::pair{1, 2}, std::pair{2, 0}}) {
      Simplex e;
      e.v[0] = s.v[static_cast<std::size_t>(i)];
      e.v[1] = s.v[static_cast<std::size_t>(j)];
      e.n = 2;
      closest_segment(e);
      Vector3d p = Vector3d::Zero();
      for (int k = 0; k < e.n; ++k)
        p += e.lambda[static_cast<std::size_t>(k)] * e.v[static_cast<std::size_t>(k)].w;
      const double d = p.squaredNorm();
      if (d < best_d) {
        best_d = d;
        best = e;
      }
    }
    s = best;
    return;
  }
  const Vector3d ap = -a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  auto keep1 = [&](int i) {
    s.v[0] = s.v[static_cast<std::size_t>(i)];
    s.n = 1;
    s.lambda[0] = 1.0;
  };
  auto keep2 = [&](int i, int j, double t) {
    const Vertex vi = s.v[static_cast<std::size_t>(i)], vj = s.v[static_cast<std::size_t>(j)];
    s.v[0] = vi;
    s.v[1] = vj;
    s.n = 2;
    s.lambda[0] = 1.0 - t;
    s.lambda[1] = t;
  };
  if (d1 <= 0.0 && d2 <= 0.0) return keep1(0);
  const Vector3d bp = -b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return keep1(1);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return keep2(0, 1, d1 / (d1 - d3));
  const Vector3d cp = -c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return keep1(2);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return keep2(0, 2, d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    return keep2(1, 2, (d4 - d3) / ((d4 - d3) + (d5 - d6)));
  }
  const double inv = 1.0 / (va + vb + vc);
  s.lambda[1] = vb * inv;
  s.lambda[2] = vc * inv;
  s.lambda[0] = 1.0 - s.lambda[1] - s.lambda[2];
  s.n = 3;
}

// Closest point to the origin on the tetrahedron: the origin inside (returns true, lambda its
// barycentric coordinates) or the nearest of the faces it lies outside of.
bool closest_tetrahedron(Simplex& s) {
  static constexpr int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  std::array<double, 4> origin_side{}, vertex_side{};
  bool outside_any = false;
  std::array<bool, 4> outside{};
  double scale = 0.0;
  for (int i = 1; i < 4; ++i)
    scale = std::max(scale, (s.v[static_cast<std::size_t>(i)].w - s.v[0].w).squaredNorm());
  const double flat = std::sqrt(kDegenerate) * scale * std::sqrt(scale);
  bool degenerate = false;
  for (int l = 0; l < 4; ++l) {
    const Vector3d& p = s.v[static_cast<std::size_t>(kFace[l][0])].w;
    const Vector3d n = (s.v[static_cast<std::size_t>(kFace[l][1])].w - p)
                           .cross(s.v[static_cast<std::size_t>(kFace[l][2])].w - p);
    origin_side[static_cast<std::size_t>(l)] = -n.dot(p);
    vertex_side[static_cast<std::size_t>(l)] = n.dot(s.v[static_cast<std::size_t>(l)].w - p);
    if (std::abs(vertex_side[static_cast<std::size_t>(l)]) <= flat) degenerate = true;
    outside[static_cast<std::size_t>(l)] =
        origin_side[static_cast<std::size_t>(l)] * vertex_side[static_cast<std::size_t>(l)] < 0.0;
    outside_any = outside_any || outside[static_cast<std::size_t>(l)];
  }
  if (!outside_any && !degenerate) {
    for (int l = 0; l < 4; ++l) {
      s.lambda[static_cast<std::size_t>(l)] =
          origin_side[static_cast<std::size_t>(l)] / vertex_side[static_cast<std::size_t>(l)];
    }
    return true;
  }
  Simplex best;
  double best_d = std::numeric_limits<double>::infinity();
  for (int l = 0; l < 4; ++l) {
    if (!degenerate && !outside[static_cast<std::size_t>(l)]) continue;
    Simplex f;
    for (int k = 0; k < 3; ++k)
      f.v[static_cast<std::size_t>(k)] = s.v[static_cast<std::size_t>(kFace[l][k])];
    f.n = 3;
    closest_triangle(f);
    Vector3d p = Vector3d::Zero();
    for (int k = 0; k < f.n; ++k)
      p += f.lambda[static_cast<std::size_t>(k)] * f.v[static_cast<std::size_t>(k)].w;
    const double d = p.squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = f;
    }
  }
  s = best;
  return false;
}

Vector3d point_of(const Simplex& s) {
  Vector3d p = Vector3d::Zero();
  for (int k = 0; k < s.n; ++k)
    p += s.lambda[static_cast<std::size_t>(k)] * s.v[static_cast<std::size_t>(k)].w;
  return p;
}

// Absolute and relative tolerance on the gap between GJK's upper bound |v| and its lower bound
// v.w / |v| [m].
constexpr double kAbsTolerance = 1e-10;
constexpr double kRelTolerance = 1e-12;
// A distance at or below this [m] counts as touching.
constexpr double kTouching = 1e-12;
constexpr int kMaxIterations = 64;

template <class SupportA, class SupportB>
ConvexDistance gjk(const SupportA& support_a, const SupportB& support_b, Vector3d v,
                   double cutoff) {
  if (v.squaredNorm() == 0.0) v = Vector3d::UnitX();
  Simplex s;
  s.v[0] = {Vector3d::Zero(), support_a(-v), support_b(v)};
  s.v[0].w = s.v[0].a - s.v[0].b;
  s.n = 1;
  s.lambda[0] = 1.0;
  v = s.v[0].w;
  ConvexDistance out;
  bool inside = false;
  double lower = 0.0;  // the best proven lower bound of the distance, max of v.w / |v|
  int it = 0;
  for (; it < kMaxIterations; ++it) {
    const double vv = v.squaredNorm();
    if (vv <= kTouching * kTouching) {
      inside = true;
      break;
    }
    const double vn = std::sqrt(vv);
    Vertex w;
    w.a = support_a(-v);
    w.b = support_b(v);
    w.w = w.a - w.b;
    // Every point of D lies on the far side of the plane through w normal to v, so v.w / |v|
    // bounds the distance from below, and |v| from above.
    lower = std::max(lower, v.dot(w.w) / vn);
    if (lower > cutoff) {
      out.iterations = it + 1;
      out.distance = lower;
      out.beyond_cutoff = true;
      return out;
    }
    const double gap = vn - lower;
    if (gap <= kAbsTolerance || gap <= kRelTolerance * vn) break;
    bool repeated = false;
    for (int k = 0; k < s.n; ++k) repeated = repeated || s.v[static_cast<std::size_t>(k)].w == w.w;
    if (repeated) break;
    const Simplex before = s;
    s.v[static_cast<std::size_t>(s.n)] = w;
    ++s.n;
    if (s.n == 2) {
      closest_segment(s);
    } else if (s.n == 3) {
      closest_triangle(s);
    } else if (closest_tetrahedron(s)) {
      inside = true;
      break;
    }
    const Vector3d v_next = point_of(s);
    // In exact arithmetic |v| strictly decreases; when rounding stalls it, the previous simplex
    // is the answer (its gap is the error bound).
    if (v_next.squaredNorm() >= vv) {
      s = before;
      break;
    }
    v = v_next;
  }
  out.iterations = it + 1;
  for (int k = 0; k < s.n; ++k) {
    out.p_A += s.lambda[static_cast<std::size_t>(k)] * s.v[static_cast<std::size_t>(k)].a;
    out.p_B += s.lambda[static_cast<std::size_t>(k)] * s.v[static_cast<std::size_t>(k)].b;
  }
  if (inside) {
    out.intersecting = true;
    out.distance = 0.0;
    out.error_bound = 0.0;
    out.p_B = out.p_A;
    return out;
  }
  out.distance = (out.p_A - out.p_B).norm();
  out.error_bound = std::max(0.0, out.distance - lower);
  return out;
}

}  // namespace

ConvexSolid ConvexSolid::box(const Eigen::Isometry3d& X_FS, const Vector3d& size) {
  check_pose(X_FS, "ConvexSolid::box");
  if (!size.allFinite() || (size.array() < 0.0).any()) {
    throw std::invalid_argument("ConvexSolid::box: expected finite edge lengths >= 0, got " +
                                text(size));
  }
  return {Kind::kBox, X_FS, 0.5 * size};
}

ConvexSolid ConvexSolid::cylinder(const Eigen::Isometry3d& X_FS, double radius, double length) {
  check_pose(X_FS, "ConvexSolid::cylinder");
  if (!std::isfinite(radius) || !std::isfinite(length) || radius < 0.0 || length < 0.0) {
    throw std::invalid_argument(
        "ConvexSolid::cylinder: expected a finite radius and length >= 0, got radius " +
        std::to_string(radius) + ", length " + std::to_string(length));
  }
  return {Kind::kCylinder, X_FS, Vector3d(radius, radius, 0.5 * length)};
}

Vector3d ConvexSolid::support(const Vector3d& d_F) const {
  const Eigen::Matrix3d& R = X_FS.linear();
  const Vector3d d = R.transpose() * d_F;
  Vector3d p;
  if (kind == Kind::kBox) {
    p = Vector3d(d.x() >= 0.0 ? half.x() : -half.x(), d.y() >= 0.0 ? half.y() : -half.y(),
                 d.z() >= 0.0 ? half.z() : -half.z());
  } else {
    const double r = std::sqrt(d.x() * d.x() + d.y() * d.y());
    p.x() = r > 0.0 ? half.x() * d.x() / r : 0.0;
    p.y() = r > 0.0 ? half.x() * d.y() / r : 0.0;
    p.z() = d.z() >= 0.0 ? half.z() : -half.z();
  }
  return X_FS.translation() + R * p;
}

double ConvexSolid::reach(const Vector3d& u_F) const {
  const Vector3d u = X_FS.linear().transpose() * u_F;
  if (kind == Kind::kBox) return u.cwiseAbs().dot(half);
  return half.z() * std::abs(u.z()) + half.x() * std::sqrt(u.x() * u.x() + u.y() * u.y());
}

double ConvexSolid::bounding_radius() const {
  return kind == Kind::kBox ? half.norm() : std::hypot(half.x(), half.z());
}

Eigen::AlignedBox3d ConvexSolid::aabb() const {
  const Eigen::Matrix3d& R = X_FS.linear();
  Vector3d e = Vector3d::Zero();
  if (kind == Kind::kBox) {
    e = R.cwiseAbs() * half;
  } else {
    // Along a world axis i the cylinder reaches h |a_i| + r sqrt(1 - a_i^2), a its unit axis.
    const Vector3d a = R.col(2);
    for (int i = 0; i < 3; ++i) {
      e[i] = half.z() * std::abs(a[i]) + half.x() * std::sqrt(std::max(0.0, 1.0 - a[i] * a[i]));
    }
  }
  const Vector3d c = X_FS.translation();
  return Eigen::AlignedBox3d(c - e, c + e);
}

bool ConvexSolid::contains(const Vector3d& p_F) const {
  const Vector3d p = X_FS.linear().transpose() * (p_F - X_FS.translation());
  if (kind == Kind::kBox) return (p.cwiseAbs().array() <= half.array()).all();
  return std::abs(p.z()) <= half.z() && p.head<2>().squaredNorm() <= half.x() * half.x();
}

ConvexSolid ConvexSolid::transformed(const Eigen::Isometry3d& X_GF) const {
  return {kind, X_GF * X_FS, half};
}

ConvexDistance convex_distance(const ConvexSolid& a, const Vector3d& t0, const Vector3d& t1,
                               const Vector3d& t2, double cutoff) {
  const auto sa = [&a](const Vector3d& d) { return a.support(d); };
  const auto sb = [&](const Vector3d& d) {
    const double d0 = d.dot(t0), d1 = d.dot(t1), d2 = d.dot(t2);
    if (d0 >= d1 && d0 >= d2) return t0;
    return d1 >= d2 ? t1 : t2;
  };
  return gjk(sa, sb, a.X_FS.translation() - (t0 + t1 + t2) / 3.0, cutoff);
}

ConvexDistance convex_distance(const ConvexSolid& a, std::span<const Vector3d> points,
                               double cutoff) {
  if (points.empty()) {
    throw std::invalid_argument("convex_distance: expected at least one hull point, got none");
  }
  const auto sa = [&a](const Vector3d& d) { return a.support(d); };
  const auto sb = [&points](const Vector3d& d) {
    std::size_t best = 0;
    double best_dot = points[0].dot(d);
    for (std::size_t i = 1; i < points.size(); ++i) {
      const double x = points[i].dot(d);
      if (x > best_dot) {
        best_dot = x;
        best = i;
      }
    }
    return points[best];
  };
  return gjk(sa, sb, a.X_FS.translation() - points[0], cutoff);
}

ConvexPolytope ConvexPolytope::from_mesh(std::span<const Vector3d> vertices,
                                         std::span<const std::array<int, 3>> triangles) {
  if (triangles.empty()) {
    throw std::invalid_argument(
        "ConvexPolytope::from_mesh: expected at least one triangle, got none");
  }
  std::vector<int> index(vertices.size(), -1);
  ConvexPolytope p;
  for (const auto& t : triangles) {
    for (int k : t) {
      if (k < 0 || static_cast<std::size_t>(k) >= vertices.size()) {
        throw std::invalid_argument("ConvexPolytope::from_mesh: triangle index " +
                                    std::to_string(k) + " outside the " +
                                    std::to_string(vertices.size()) + " vertices");
      }
      if (index[static_cast<std::size_t>(k)] < 0) {
        index[static_cast<std::size_t>(k)] = static_cast<int>(p.vertices.size());
        p.vertices.push_back(vertices[static_cast<std::size_t>(k)]);
      }
    }
  }
  std::vector<std::vector<int>> adj(p.vertices.size());
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = index[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])];
      const int b = index[static_cast<std::size_t>(t[static_cast<std::size_t>((k + 1) % 3)])];
      if (a == b) continue;
      adj[static_cast<std::size_t>(a)].push_back(b);
      adj[static_cast<std::size_t>(b)].push_back(a);
    }
  }
  p.offsets.push_back(0);
  for (auto& n : adj) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
    p.neighbors.insert(p.neighbors.end(), n.begin(), n.end());
    p.offsets.push_back(static_cast<int>(p.neighbors.size()));
  }
  for (const Vector3d& v : p.vertices) p.center += v;
  p.center /= static_cast<double>(p.vertices.size());
  p.flat.assign(p.vertices.size(), 1);
  for (std::size_t i = 0; i < p.vertices.size(); ++i) {
    const Vector3d& v = p.vertices[i];
    Vector3d n = Vector3d::Zero();
    double scale = 0.0;
    for (int k = p.offsets[i]; k < p.offsets[i + 1]; ++k) {
      scale = std::max(
          scale,
          (p.vertices[static_cast<std::size_t>(p.neighbors[static_cast<std::size_t>(k)])] - v)
              .norm());
    }
    for (int k = p.offsets[i]; k < p.offsets[i + 1] && n.squaredNorm() == 0.0; ++k) {
      for (int l = k + 1; l < p.offsets[i + 1]; ++l) {
        const Vector3d c =
            (p.vertices[static_cast<std::size_t>(p.neighbors[static_cast<std::size_t>(k)])] - v)
                .cross(
                    p.vertices[static_cast<std::size_t>(p.neighbors[static_cast<std::size_t>(l)])] -
                    v);
        if (c.norm() > 1e-6 * scale * scale) {
          n = c.normalized();
          break;
        }
      }
    }
    if (n.squaredNorm() == 0.0) continue;  // collinear edges only: treat as flat
    for (int k = p.offsets[i]; k < p.offsets[i + 1]; ++k) {
      const Vector3d e =
          p.vertices[static_cast<std::size_t>(p.neighbors[static_cast<std::size_t>(k)])] - v;
      if (std::abs(n.dot(e)) > 1e-9 * scale) {
        p.flat[i] = 0;
        break;
      }
    }
  }
  for (int k = 0; k < 14; ++k) {
    const Vector3d d =
        k < 6 ? Vector3d((k / 2 == 0) * (k % 2 ? -1.0 : 1.0), (k / 2 == 1) * (k % 2 ? -1.0 : 1.0),
                         (k / 2 == 2) * (k % 2 ? -1.0 : 1.0))
              : Vector3d((k - 6) & 1 ? -1.0 : 1.0, (k - 6) & 2 ? -1.0 : 1.0,
                         (k - 6) & 4 ? -1.0 : 1.0);
    int arg = 0;
    for (std::size_t i = 1; i < p.vertices.size(); ++i) {
      if (p.vertices[i].dot(d) > p.vertices[static_cast<std::size_t>(arg)].dot(d))
        arg = static_cast<int>(i);
    }
    p.seeds[static_cast<std::size_t>(k)] = arg;
  }
  return p;
}

int ConvexPolytope::support_index(const Vector3d& d, int start) const {
  int v = start;
  if (v < 0) {
    v = seeds[0];
    for (int s : seeds) {
      if (vertices[static_cast<std::size_t>(s)].dot(d) >
          vertices[static_cast<std::size_t>(v)].dot(d))
        v = s;
    }
  }
  double best = vertices[static_cast<std::size_t>(v)].dot(d);
  for (std::size_t guard = 0; guard <= vertices.size(); ++guard) {
    int next = -1;
    bool tie = false;
    for (int k = offsets[static_cast<std::size_t>(v)]; k < offsets[static_cast<std::size_t>(v) + 1];
         ++k) {
      const int u = neighbors[static_cast<std::size_t>(k)];
      const double x = vertices[static_cast<std::size_t>(u)].dot(d);
      if (x > best) {
        best = x;
        next = u;
      } else if (x == best) {
        tie = true;
      }
    }
    if (next < 0) {
      if (!tie || !flat[static_cast<std::size_t>(v)]) return v;
      break;  // a level neighbour inside a flat face: the climb may stand on the wrong face
    }
    v = next;
  }
  int arg = 0;
  best = vertices[0].dot(d);
  for (std::size_t i = 1; i < vertices.size(); ++i) {
    const double x = vertices[i].dot(d);
    if (x > best) {
      best = x;
      arg = static_cast<int>(i);
    }
  }
  return arg;
}

ConvexDistance convex_distance(const ConvexSolid& a, const ConvexPolytope& b, double cutoff) {
  if (b.vertices.empty()) {
    throw std::invalid_argument("convex_distance: expected a polytope with vertices, got none");
  }
  const auto sa = [&a](const Vector3d& d) { return a.support(d); };
  int last = -1;  // warm start: GJK's directions change little between iterations
  const auto sb = [&b, &last](const Vector3d& d) {
    last = b.support_index(d, last);
    return b.vertices[static_cast<std::size_t>(last)];
  };
  return gjk(sa, sb, a.X_FS.translation() - b.center, cutoff);
}

ConvexDistance convex_distance(const ConvexSolid& a, const ConvexSolid& b) {
  const auto sa = [&a](const Vector3d& d) { return a.support(d); };
  const auto sb = [&b](const Vector3d& d) { return b.support(d); };
  return gjk(sa, sb, a.X_FS.translation() - b.X_FS.translation(),
             std::numeric_limits<double>::infinity());
}

}  // namespace hurdle::geometry
