#include "geometry/distance.hpp"

namespace hurdle::geometry {
namespace core {
namespace {

using Eigen::Vector3d;

// A triangle with its plane: n = (v1 - v0) x (v2 - v0) and the in-plane inward edge normals
// m_k = n x (v_{k+1} - v_k), so that a point p projects inside iff m_k . (p - v_k) >= 0 for all k.
struct PlanarTriangle {
  const Vector3d& v0;
  const Vector3d& v1;
  const Vector3d& v2;
  Vector3d n;
  double nn;
  bool planar;
  Vector3d m0, m1, m2;

  PlanarTriangle(const Vector3d& a, const Vector3d& b, const Vector3d& c) : v0(a), v1(b), v2(c) {
    const Vector3d e0 = b - a;
    const Vector3d e2 = c - a;
    n = e0.cross(e2);
    nn = n.squaredNorm();
    planar = nn > kDegenerateSin2 * e0.squaredNorm() * e2.squaredNorm();
    if (planar) {
      m0 = n.cross(e0);
      m1 = n.cross(c - b);
      m2 = n.cross(a - c);
    }
  }
  double plane_offset(const Vector3d& p) const { return n.dot(p - v0); }
  bool projects_inside(const Vector3d& p) const {
    return m0.dot(p - v0) >= 0.0 && m1.dot(p - v1) >= 0.0 && m2.dot(p - v2) >= 0.0;
  }
  Vector3d project(const Vector3d& p, double offset) const { return p - n * (offset / nn); }
};

inline void keep_nearer(CorePoints& best, const CorePoints& candidate) {
  if (candidate.distance_squared < best.distance_squared) best = candidate;
}

// If the segment p q crosses the plane of a planar triangle strictly and the crossing point lies
// inside it, writes the point and returns true. s_p, s_q: plane offsets of p and q.
inline bool crossing_point(const PlanarTriangle& tri, const Vector3d& p, const Vector3d& q,
                           double s_p, double s_q, Vector3d* x) {
  if (!((s_p < 0.0 && s_q > 0.0) || (s_p > 0.0 && s_q < 0.0))) return false;
  *x = p + (q - p) * (s_p / (s_p - s_q));
  return tri.projects_inside(*x);
}

}  // namespace

CorePoints segment_triangle(const Vector3d& a0, const Vector3d& a1, const Vector3d& b0,
                            const Vector3d& b1, const Vector3d& b2) {
  // The triangle's edges first. For the closest points p, q of the segment and an edge, segment
  // optimality keeps both on their side of the plane through them normal to v = q - p; if the
  // triangle's third vertex is on its side too, the plane separates segment and triangle and
  // (p, q) is the answer.
  const Vector3d* v[3] = {&b0, &b1, &b2};
  CorePoints best{a0, b0, std::numeric_limits<double>::infinity()};
  for (int j = 0; j < 3; ++j) {
    const CorePoints cp = segment_segment(a0, a1, *v[j], *v[(j + 1) % 3]);
    if ((*v[(j + 2) % 3] - cp.p_B).dot(cp.p_B - cp.p_A) >= 0.0) return cp;
    keep_nearer(best, cp);
  }
  // Not separated by an edge pair: the segment crosses the face, or an end over the face is
  // nearest (an end outside it is covered by the edges).
  const PlanarTriangle tri(b0, b1, b2);
  if (tri.planar) {
    const double s0 = tri.plane_offset(a0);
    const double s1 = tri.plane_offset(a1);
    Vector3d x;
    if (crossing_point(tri, a0, a1, s0, s1, &x)) return {x, x, 0.0};
    if (tri.projects_inside(a0)) keep_nearer(best, {a0, tri.project(a0, s0), s0 * s0 / tri.nn});
    if (tri.projects_inside(a1)) keep_nearer(best, {a1, tri.project(a1, s1), s1 * s1 / tri.nn});
  }
  return best;
}

namespace {

// If all of `v` lie on one side of the planar triangle `tri` (offsets `s`) and the vertex
// nearest to its plane projects inside it, that vertex-face pair is the answer.
bool one_sided_vertex_face(const PlanarTriangle& tri, const Vector3d* const v[3], const double s[3],
                           bool vertex_is_A, CorePoints* out) {
  const bool one_side =
      (s[0] >= 0.0 && s[1] >= 0.0 && s[2] >= 0.0) || (s[0] <= 0.0 && s[1] <= 0.0 && s[2] <= 0.0);
  if (!one_side) return false;
  int k = 0;
  if (std::abs(s[1]) < std::abs(s[k])) k = 1;
  if (std::abs(s[2]) < std::abs(s[k])) k = 2;
  if (!tri.projects_inside(*v[k])) return false;
  const Vector3d q = tri.project(*v[k], s[k]);
  const double d2 = s[k] * s[k] / tri.nn;
  *out = vertex_is_A ? CorePoints{*v[k], q, d2} : CorePoints{q, *v[k], d2};
  return true;
}

}  // namespace

CorePoints triangle_triangle(const Vector3d& a0, const Vector3d& a1, const Vector3d& a2,
                             const Vector3d& b0, const Vector3d& b1, const Vector3d& b2) {
  const Vector3d* va[3] = {&a0, &a1, &a2};
  const Vector3d* vb[3] = {&b0, &b1, &b2};

  // Edge pairs first, each with the separating-plane certificate (the test of Larsen et al.'s
  // PQP): for the closest points p, q of edges A_i and B_j, segment optimality keeps both edges
  // on their side of the plane through p and q normal to v = q - p. If the third vertices are on
  // their sides too, the plane separates the triangles and (p, q) is the answer. For separated
  // triangles this usually ends the search after a few of the nine pairs.
  CorePoints edges[9];
  int best_edge = 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const int k = 3 * i + j;
      edges[k] = segment_segment(*va[i], *va[(i + 1) % 3], *vb[j], *vb[(j + 1) % 3]);
      const Vector3d v = edges[k].p_B - edges[k].p_A;
      if ((*va[(i + 2) % 3] - edges[k].p_A).dot(v) <= 0.0 &&
          (*vb[(j + 2) % 3] - edges[k].p_B).dot(v) >= 0.0) {
        return edges[k];
      }
      if (edges[k].distance_squared < edges[best_edge].distance_squared) best_edge = k;
    }
  }

  // No edge pair separates: the answer is a vertex over the other's face, or the triangles meet.
  const PlanarTriangle ta(a0, a1, a2);
  const PlanarTriangle tb(b0, b1, b2);
  double sa[3] = {0.0, 0.0, 0.0};  // offsets of A's vertices from B's plane
  double sb[3] = {0.0, 0.0, 0.0};
  CorePoints early;
  if (tb.planar) {
    for (int i = 0; i < 3; ++i) sa[i] = tb.plane_offset(*va[i]);
    if (one_sided_vertex_face(tb, va, sa, true, &early)) return early;
  }
  if (ta.planar) {
    for (int i = 0; i < 3; ++i) sb[i] = ta.plane_offset(*vb[i]);
    if (one_sided_vertex_face(ta, vb, sb, false, &early)) return early;
  }
  // Intersection: when two triangles meet (not coplanar), an edge of one pierces the other.
  Vector3d x;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    if (tb.planar && crossing_point(tb, *va[i], *va[j], sa[i], sa[j], &x)) return {x, x, 0.0};
    if (ta.planar && crossing_point(ta, *vb[i], *vb[j], sb[i], sb[j], &x)) return {x, x, 0.0};
  }
  // Otherwise (touching, coplanar, or straddling planes beside each other): the nearest of the
  // edge pairs and of the vertices that project inside the other face.
  CorePoints best = edges[best_edge];
  if (tb.planar) {
    for (int i = 0; i < 3; ++i) {
      const double d2 = sa[i] * sa[i] / tb.nn;
      if (d2 < best.distance_squared && tb.projects_inside(*va[i])) {
        best = {*va[i], tb.project(*va[i], sa[i]), d2};
      }
    }
  }
  if (ta.planar) {
    for (int i = 0; i < 3; ++i) {
      const double d2 = sb[i] * sb[i] / ta.nn;
      if (d2 < best.distance_squared && ta.projects_inside(*vb[i])) {
        best = {ta.project(*vb[i], sb[i]), *vb[i], d2};
      }
    }
  }
  return best;
}

}  // namespace core

namespace detail {
namespace {

using Eigen::Vector3d;

// The direction of the longest edge of a core (zero for a point-like core).
Vector3d principal_direction(const Ssv& s) {
  Vector3d best = Vector3d::Zero();
  for (int i = 0; i < s.vertex_count(); ++i) {
    for (int j = i + 1; j < s.vertex_count(); ++j) {
      const Vector3d d = s.vertex(j) - s.vertex(i);
      if (d.squaredNorm() > best.squaredNorm()) best = d;
    }
  }
  return best;
}

bool planar_normal(const Ssv& s, Vector3d* n) {
  if (s.type() != SsvType::kTriangle) return false;
  const Vector3d& a = s.vertex(0);
  const Vector3d& b = s.vertex(1);
  const Vector3d& c = s.vertex(2);
  if (core::is_degenerate_triangle(a, b, c)) return false;
  *n = (b - a).cross(c - a).normalized();
  return true;
}

Vector3d perpendicular(const Vector3d& d) {
  Vector3d u = d.cross(Vector3d::UnitZ());
  if (u.squaredNorm() <= 1e-6 * d.squaredNorm()) u = d.cross(Vector3d::UnitX());
  return u.normalized();
}

}  // namespace

Vector3d touching_direction(const Ssv& a, const Ssv& b) {
  Vector3d n;
  if (!planar_normal(a, &n) && !planar_normal(b, &n)) {
    const Vector3d da = principal_direction(a);
    const Vector3d db = principal_direction(b);
    const Vector3d cross = da.cross(db);
    if (cross.squaredNorm() > 1e-12 * da.squaredNorm() * db.squaredNorm() &&
        cross.squaredNorm() > 0.0) {
      n = cross.normalized();
    } else if (da.squaredNorm() > 0.0) {
      n = perpendicular(da);
    } else if (db.squaredNorm() > 0.0) {
      n = perpendicular(db);
    } else {
      return Vector3d::UnitZ();  // two coincident points: nothing to go by
    }
  }
  // From B towards A where the centroids tell; otherwise a fixed sign (largest component > 0).
  const Vector3d c_BA = a.centroid() - b.centroid();
  const double along = n.dot(c_BA);
  if (std::abs(along) > 1e-12 * (1.0 + c_BA.norm())) {
    if (along < 0.0) n = -n;
  } else {
    Eigen::Index k = 0;
    n.cwiseAbs().maxCoeff(&k);
    if (n[k] < 0.0) n = -n;
  }
  return n;
}

}  // namespace detail
}  // namespace hurdle::geometry
