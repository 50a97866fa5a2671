#include "datasets/ground_truth.hpp"

#include "datasets/ray_parity_internal.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

#include "geometry/distance.hpp"

namespace hurdle::datasets {
namespace {

using Eigen::AlignedBox3d;
using Eigen::Vector3d;
using geometry::ConvexSolid;

// The parity rays run along this direction, off every axis and every built-in shape's faces.
const Vector3d kRayDirection = Vector3d(0.5381, 0.6017, 0.5903).normalized();

double box_distance(const AlignedBox3d& a, const AlignedBox3d& b) {
  const Vector3d gap = (a.min() - b.max()).cwiseMax(b.min() - a.max()).cwiseMax(0.0);
  return gap.norm();
}

struct ObstacleMesh {
  int id = 0;
  SceneObstacle motion;     // the obstacle's pose and motion (its mesh moved into v and t)
  std::vector<Vector3d> v;  // in O
  std::vector<std::array<int, 3>> t;
  std::vector<AlignedBox3d> tri_box;
  AlignedBox3d box_O;
  bool closed = false;
  bool convex = false;                // closed and every vertex on or behind every triangle's plane
  std::vector<Vector3d> hull;         // the referenced vertices (convex meshes: the volume's hull)
  geometry::ConvexPolytope polytope;  // convex meshes: vertices and edges for hill climbing
  RTCScene scene = nullptr;

  Eigen::Isometry3d pose_at(double time) const { return motion.pose_at(time); }
  const Vector3d& vertex(int tri, int k) const {
    return v[static_cast<std::size_t>(
        t[static_cast<std::size_t>(tri)][static_cast<std::size_t>(k)])];
  }
};

// Closed: every undirected edge belongs to exactly two triangles.
bool is_closed(const std::vector<std::array<int, 3>>& tris) {
  std::map<std::pair<int, int>, int> edges;
  for (const auto& t : tris) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[static_cast<std::size_t>(k)], b = t[static_cast<std::size_t>((k + 1) % 3)];
      ++edges[{std::min(a, b), std::max(a, b)}];
    }
  }
  for (const auto& [e, n] : edges) {
    if (n != 2) return false;
  }
  return !edges.empty();
}

// A closed mesh bounds a convex volume iff every vertex lies on or behind every facet's plane
// (outward winding, as Shape's meshes wind). Checked up to 5e7 vertex-plane tests; larger meshes
// count as non-convex and take the BVH path.
bool is_convex(const std::vector<Vector3d>& hull, const std::vector<std::array<int, 3>>& tris,
               const std::vector<Vector3d>& v, const AlignedBox3d& box) {
  if (static_cast<double>(hull.size()) * static_cast<double>(tris.size()) > 5e7) return false;
  const double eps = 1e-9 * (1.0 + box.diagonal().norm());
  for (const auto& t : tris) {
    const Vector3d& a = v[static_cast<std::size_t>(t[0])];
    const Vector3d n =
        (v[static_cast<std::size_t>(t[1])] - a).cross(v[static_cast<std::size_t>(t[2])] - a);
    const double len = n.norm();
    if (!(len > 1e-300)) continue;  // a degenerate facet has no plane to be behind
    const Vector3d u = n / len;
    for (const Vector3d& p : hull) {
      if (u.dot(p - a) > eps) return false;
    }
  }
  return true;
}

// Exact (double precision) ray-triangle crossing for the brute-force parity: Moeller and
// Trumbore, "Fast, minimum storage ray-triangle intersection", J. Graphics Tools, 1997.
bool ray_crosses(const Vector3d& o, const Vector3d& d, const Vector3d& a, const Vector3d& b,
                 const Vector3d& c) {
  const Vector3d e1 = b - a, e2 = c - a;
  const Vector3d p = d.cross(e2);
  const double det = e1.dot(p);
  if (det == 0.0) return false;
  const double inv = 1.0 / det;
  const Vector3d s = o - a;
  const double u = s.dot(p) * inv;
  if (u < 0.0 || u > 1.0) return false;
  const Vector3d q = s.cross(e1);
  const double w = d.dot(q) * inv;
  if (w < 0.0 || u + w > 1.0) return false;
  return e2.dot(q) * inv > 0.0;
}

}  // namespace

double floor_distance(const ConvexSolid& solid_W, Vector3d* p_W) {
  const Vector3d p = solid_W.support(-Vector3d::UnitZ());
  if (p_W) *p_W = p;
  return p.z();
}

void TrueClearance::Options::validate() const {
  if (!std::isfinite(max_distance) || !(max_distance > 0.0)) {
    throw std::invalid_argument("TrueClearance: expected max_distance finite and > 0 [m], got " +
                                std::to_string(max_distance));
  }
}

struct TrueClearance::Impl {
  Options options;
  RTCDevice device = nullptr;
  std::vector<ObstacleMesh> meshes;
  int triangles = 0;

  ~Impl() {
    for (ObstacleMesh& m : meshes) {
      if (m.scene) rtcReleaseScene(m.scene);
    }
    if (device) rtcReleaseDevice(device);
  }

  void check(const char* what) const {
    const RTCError e = rtcGetDeviceError(device);
    if (e != RTC_ERROR_NONE) {
      throw std::runtime_error(std::string("TrueClearance: Embree ") + what +
                               " failed with error " + std::to_string(static_cast<int>(e)));
    }
  }

  // The candidate triangles of one obstacle for a solid in O: those whose lower bound is below
  // the running upper bound `ub`. With q the triangle's point nearest the solid's centre c and
  // n = (q - c) / |q - c|, the triangle lies beyond the plane through q normal to n (q is the
  // nearest point of a convex set) and the solid reaches at most reach(n) along n, so
  // |q - c| - reach(n) bounds the distance from below (as does the AABB gap); c and the solid's
  // support point along n are points of the solid, so their distances to the triangle bound it
  // from above. The query sphere about c shrinks to ub + R (R the bounding radius) as ub falls.
  struct Candidate {
    double lower;
    int prim;
    bool operator<(const Candidate& o) const { return lower < o.lower; }
  };
  struct Collect {
    const ObstacleMesh* mesh;
    const ConvexSolid* solid_O;
    Vector3d c;
    AlignedBox3d box_s;
    double R;
    double ub;
    std::vector<Candidate>* candidates;
  };
  static bool collect(RTCPointQueryFunctionArguments* args) {
    auto* q = static_cast<Collect*>(args->userPtr);
    const int prim = static_cast<int>(args->primID);
    const double gap = box_distance(q->box_s, q->mesh->tri_box[static_cast<std::size_t>(prim)]);
    if (gap >= q->ub) return false;
    const Vector3d& a = q->mesh->vertex(prim, 0);
    const Vector3d& b = q->mesh->vertex(prim, 1);
    const Vector3d& c = q->mesh->vertex(prim, 2);
    const Vector3d qc = geometry::core::closest_point_on_triangle(q->c, a, b, c) - q->c;
    const double dc = qc.norm();
    double lower = gap, upper = dc;
    if (dc > 0.0) {
      const Vector3d n = qc / dc;
      lower = std::max(gap, dc - q->solid_O->reach(n));
      if (lower >= q->ub) return false;
      const Vector3d p = q->solid_O->support(n);
      upper = std::min(upper, (geometry::core::closest_point_on_triangle(p, a, b, c) - p).norm());
    }
    q->candidates->push_back({lower, prim});
    if (upper >= q->ub) return false;
    q->ub = upper;
    args->query->radius = pad_radius(q->ub + q->R);
    return true;
  }

  // The float query radius for a double one: rounded up, and grown by the float rounding of the
  // BVH's vertices (relative 1e-7 of coordinates about 1 m) so no nearer triangle is culled.
  static float pad_radius(double r) {
    return std::nextafter(static_cast<float>(r * (1.0 + 1e-6) + 1e-6),
                          std::numeric_limits<float>::infinity());
  }

  // Ray parity of p (in O) against the obstacle's BVH.
  bool inside(const ObstacleMesh& m, const Vector3d& p) const {
    return internal::inside_by_ray_parity(m.scene, p);
  }

  void query_one(const ConvexSolid& solid_W, std::span<const std::pair<double, int>> order,
                 std::span<const Eigen::Isometry3d> X_OW, std::span<const Eigen::Isometry3d> X_WO,
                 std::vector<Candidate>& candidates, double cut, SolidClearance& out) const {
    out = SolidClearance{};
    out.floor_distance = floor_distance(solid_W, &out.p_floor_W);
    const double R = solid_W.bounding_radius();
    double best = cut;
    bool found = false;
    for (const auto& [lb, j] : order) {
      if (lb >= best || best == 0.0) break;
      const ObstacleMesh& m = meshes[static_cast<std::size_t>(j)];
      const ConvexSolid solid_O = solid_W.transformed(X_OW[static_cast<std::size_t>(j)]);
      const Vector3d c = solid_O.X_FS.translation();
      Collect q{&m, &solid_O, c, solid_O.aabb(), R, best, &candidates};
      if (box_distance(q.box_s, m.box_O) >= best) continue;
      if (m.convex && options.convex_hulls) {
        // A convex obstacle is its vertices' hull: one GJK against the volume (containment
        // either way included) instead of one per triangle.
        const geometry::ConvexDistance d = geometry::convex_distance(solid_O, m.polytope, best);
        if (d.beyond_cutoff || d.distance >= best) continue;
        best = d.distance;
        found = true;
        out.intersecting = d.intersecting;
        out.obstacle_id = m.id;
        out.p_solid_W = X_WO[static_cast<std::size_t>(j)] * d.p_A;
        out.p_obstacle_W = X_WO[static_cast<std::size_t>(j)] * d.p_B;
        continue;
      }
      candidates.clear();
      RTCPointQuery pq;
      pq.x = static_cast<float>(c.x());
      pq.y = static_cast<float>(c.y());
      pq.z = static_cast<float>(c.z());
      pq.time = 0.0f;
      pq.radius = pad_radius(best + R);
      RTCPointQueryContext ctx;
      rtcInitPointQueryContext(&ctx);
      rtcPointQuery(m.scene, &pq, &ctx, &Impl::collect, &q);
      // Best first: exact distances in the order of the lower bounds, until the next bound is
      // not below the best distance found.
      std::sort(candidates.begin(), candidates.end());
      bool hit = false, touching = false;
      Vector3d p_solid = Vector3d::Zero(), p_obstacle = Vector3d::Zero();
      for (const Candidate& k : candidates) {
        if (k.lower >= best) break;
        const geometry::ConvexDistance d = geometry::convex_distance(
            solid_O, m.vertex(k.prim, 0), m.vertex(k.prim, 1), m.vertex(k.prim, 2), best);
        if (d.beyond_cutoff || d.distance >= best) continue;
        best = d.distance;
        hit = true;
        touching = d.intersecting;
        p_solid = d.p_A;
        p_obstacle = d.p_B;
        if (touching) break;
      }
      if (!touching && m.closed && m.box_O.contains(q.box_s) && inside(m, c)) {
        // No triangle meets the solid and its centre is inside: the whole solid is.
        hit = touching = true;
        best = 0.0;
        p_solid = p_obstacle = c;
      }
      if (!hit) continue;
      found = true;
      out.intersecting = touching;
      out.obstacle_id = m.id;
      out.p_solid_W = X_WO[static_cast<std::size_t>(j)] * p_solid;
      out.p_obstacle_W = X_WO[static_cast<std::size_t>(j)] * p_obstacle;
    }
    out.distance = best;
    out.beyond = !found;
  }
};

TrueClearance::TrueClearance(const Scene& scene, Options options)
    : impl_(std::make_unique<Impl>()) {
  options.validate();
  Impl& im = *impl_;
  im.options = options;
  im.device = rtcNewDevice("threads=1");
  if (!im.device) throw std::runtime_error("TrueClearance: Embree's rtcNewDevice failed");
  for (const SceneObstacle& o : scene.obstacles) {
    ObstacleMesh m;
    m.id = o.id;
    m.motion = o;
    m.v = std::move(m.motion.shape.mesh_O.vertices);
    m.t = std::move(m.motion.shape.mesh_O.triangles);
    if (m.t.empty()) {
      throw std::invalid_argument("TrueClearance: obstacle " + std::to_string(o.id) +
                                  " has an empty mesh (expected at least one triangle)");
    }
    if (!o.X_WO.matrix().allFinite() || !o.v_W.allFinite() || !std::isfinite(o.move_from)) {
      throw std::invalid_argument("TrueClearance: obstacle " + std::to_string(o.id) +
                                  ": expected a finite pose, velocity and move_from");
    }
    for (const auto& tri : m.t) {
      AlignedBox3d b;
      for (int k : tri) {
        if (k < 0 || static_cast<std::size_t>(k) >= m.v.size()) {
          throw std::invalid_argument("TrueClearance: obstacle " + std::to_string(o.id) +
                                      ": triangle index " + std::to_string(k) + " outside its " +
                                      std::to_string(m.v.size()) + " vertices");
        }
        b.extend(m.v[static_cast<std::size_t>(k)]);
      }
      m.tri_box.push_back(b);
      m.box_O.extend(b);
    }
    if (!m.box_O.min().allFinite() || !m.box_O.max().allFinite()) {
      throw std::invalid_argument("TrueClearance: obstacle " + std::to_string(o.id) +
                                  " has non-finite vertices");
    }
    m.closed = is_closed(m.t);
    {
      std::vector<char> used(m.v.size(), 0);
      for (const auto& tri : m.t) {
        for (int k : tri) used[static_cast<std::size_t>(k)] = 1;
      }
      for (std::size_t i = 0; i < m.v.size(); ++i) {
        if (used[i]) m.hull.push_back(m.v[i]);
      }
    }
    m.convex = m.closed && is_convex(m.hull, m.t, m.v, m.box_O);
    if (m.convex) m.polytope = geometry::ConvexPolytope::from_mesh(m.v, m.t);
    m.scene = rtcNewScene(im.device);
    rtcSetSceneFlags(m.scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(m.scene, RTC_BUILD_QUALITY_HIGH);
    RTCGeometry g = rtcNewGeometry(im.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.v.size()));
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), m.t.size()));
    im.check("allocating geometry buffers");
    for (std::size_t i = 0; i < m.v.size(); ++i) {
      for (int k = 0; k < 3; ++k)
        vb[3 * i + static_cast<std::size_t>(k)] = static_cast<float>(m.v[i][k]);
    }
    for (std::size_t i = 0; i < m.t.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        ib[3 * i + static_cast<std::size_t>(k)] =
            static_cast<unsigned>(m.t[i][static_cast<std::size_t>(k)]);
      }
    }
    rtcCommitGeometry(g);
    rtcAttachGeometry(m.scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(m.scene);
    im.check("building an obstacle's BVH");
    im.triangles += static_cast<int>(m.t.size());
    im.meshes.push_back(std::move(m));
  }
}

TrueClearance::~TrueClearance() = default;
TrueClearance::TrueClearance(TrueClearance&&) noexcept = default;
TrueClearance& TrueClearance::operator=(TrueClearance&&) noexcept = default;

int TrueClearance::convex_obstacle_count() const {
  int n = 0;
  for (const ObstacleMesh& m : impl_->meshes) n += m.convex && impl_->options.convex_hulls;
  return n;
}
int TrueClearance::obstacle_count() const { return static_cast<int>(impl_->meshes.size()); }
int TrueClearance::triangle_count() const { return impl_->triangles; }
const TrueClearance::Options& TrueClearance::options() const { return impl_->options; }

int TrueClearance::run(std::span<const ConvexSolid> solids_W, double t,
                       std::vector<SolidClearance>& out, bool least) const {
  if (!std::isfinite(t)) {
    throw std::invalid_argument("TrueClearance::query: expected a finite time, got " +
                                std::to_string(t));
  }
  const Impl& im = *impl_;
  const std::size_t n = im.meshes.size();
  out.resize(solids_W.size());
  // Per-thread scratch, so that a query allocates nothing once the buffers have grown (const
  // queries may run concurrently on different threads).
  thread_local std::vector<Eigen::Isometry3d> X_WO, X_OW;
  thread_local std::vector<AlignedBox3d> box_W;
  thread_local std::vector<std::pair<double, int>> order, solid_order;
  thread_local std::vector<std::vector<std::pair<double, int>>> orders;
  thread_local std::vector<Impl::Candidate> candidates;
  X_WO.resize(n);
  X_OW.resize(n);
  box_W.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    X_WO[j] = im.meshes[j].pose_at(t);
    X_OW[j] = X_WO[j].inverse();
    // The obstacle's AABB in W: its box in O rotated, which holds the mesh.
    const AlignedBox3d& b = im.meshes[j].box_O;
    const Vector3d e = X_WO[j].linear().cwiseAbs() * (0.5 * b.sizes());
    const Vector3d c = X_WO[j] * b.center();
    box_W[j] = AlignedBox3d(c - e, c + e);
  }
  // Per solid, the obstacles in the order of their AABB gaps.
  if (orders.size() < solids_W.size()) orders.resize(solids_W.size());
  solid_order.resize(solids_W.size());
  for (std::size_t i = 0; i < solids_W.size(); ++i) {
    const ConvexSolid& s = solids_W[i];
    if (!s.X_FS.matrix().allFinite() || !s.half.allFinite()) {
      throw std::invalid_argument("TrueClearance::query: solid " + std::to_string(i) +
                                  ": expected a finite pose and size, got non-finite values");
    }
    const AlignedBox3d box_s = s.aabb();
    order.resize(n);
    for (std::size_t j = 0; j < n; ++j)
      order[j] = {box_distance(box_s, box_W[j]), static_cast<int>(j)};
    std::sort(order.begin(), order.end());
    orders[i].assign(order.begin(), order.end());
    solid_order[i] = {n ? order[0].first : std::numeric_limits<double>::infinity(),
                      static_cast<int>(i)};
  }
  if (!least) {
    for (std::size_t i = 0; i < solids_W.size(); ++i) {
      im.query_one(solids_W[i], orders[i], X_OW, X_WO, candidates, im.options.max_distance, out[i]);
    }
    return -1;
  }
  // The least over the solids: nearest AABB first, the running least as every later cut-off.
  std::sort(solid_order.begin(), solid_order.end());
  double cut = im.options.max_distance;
  int arg = -1;
  for (const auto& [lb, i] : solid_order) {
    SolidClearance& o = out[static_cast<std::size_t>(i)];
    if (lb >= cut || cut == 0.0) {
      o = SolidClearance{};
      o.floor_distance = floor_distance(solids_W[static_cast<std::size_t>(i)], &o.p_floor_W);
      o.distance = cut;
      o.beyond = true;
      continue;
    }
    im.query_one(solids_W[static_cast<std::size_t>(i)], orders[static_cast<std::size_t>(i)], X_OW,
                 X_WO, candidates, cut, o);
    if (!o.beyond) {
      cut = o.distance;
      arg = i;
    }
  }
  return arg;
}

void TrueClearance::query(std::span<const ConvexSolid> solids_W, double t,
                          std::vector<SolidClearance>& out) const {
  run(solids_W, t, out, false);
}

int TrueClearance::query_least(std::span<const ConvexSolid> solids_W, double t,
                               std::vector<SolidClearance>& out) const {
  return run(solids_W, t, out, true);
}

std::vector<SolidClearance> TrueClearance::query(std::span<const ConvexSolid> solids_W,
                                                 double t) const {
  std::vector<SolidClearance> out;
  query(solids_W, t, out);
  return out;
}

std::vector<SolidClearance> TrueClearance::query_brute_force(std::span<const ConvexSolid> solids_W,
                                                             double t) const {
  const Impl& im = *impl_;
  std::vector<SolidClearance> out(solids_W.size());
  for (std::size_t i = 0; i < solids_W.size(); ++i) {
    SolidClearance& c = out[i];
    c.floor_distance = floor_distance(solids_W[i], &c.p_floor_W);
    double best = std::numeric_limits<double>::infinity();
    for (const ObstacleMesh& m : im.meshes) {
      const Eigen::Isometry3d X_WO = m.pose_at(t);
      const ConvexSolid s = solids_W[i].transformed(X_WO.inverse());
      double least = std::numeric_limits<double>::infinity();
      geometry::ConvexDistance least_d;
      for (int k = 0; k < static_cast<int>(m.t.size()); ++k) {
        const geometry::ConvexDistance d =
            geometry::convex_distance(s, m.vertex(k, 0), m.vertex(k, 1), m.vertex(k, 2));
        if (d.distance < least) {
          least = d.distance;
          least_d = d;
        }
      }
      if (!least_d.intersecting && m.closed) {
        const Vector3d p = s.X_FS.translation();
        int crossings = 0;
        for (int k = 0; k < static_cast<int>(m.t.size()); ++k) {
          crossings +=
              ray_crosses(p, kRayDirection, m.vertex(k, 0), m.vertex(k, 1), m.vertex(k, 2));
        }
        if (crossings % 2 == 1) {
          least = 0.0;
          least_d.intersecting = true;
          least_d.p_A = least_d.p_B = p;
        }
      }
      if (least < best) {
        best = least;
        c.distance = least;
        c.intersecting = least_d.intersecting;
        c.obstacle_id = m.id;
        c.p_solid_W = X_WO * least_d.p_A;
        c.p_obstacle_W = X_WO * least_d.p_B;
      }
    }
    if (!(best < im.options.max_distance)) {
      c.distance = im.options.max_distance;
      c.beyond = true;
      c.intersecting = false;
      c.obstacle_id = -1;
      c.p_solid_W = c.p_obstacle_W = Vector3d::Zero();
    }
  }
  return out;
}

}  // namespace hurdle::datasets
