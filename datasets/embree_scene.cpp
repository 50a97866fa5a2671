#include "datasets/embree_scene.hpp"

#include "datasets/ray_parity_internal.hpp"

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "geometry/distance.hpp"

namespace hurdle::datasets {
namespace {

using Eigen::Vector3d;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Mesh {
  int label;  // the obstacle's id
  std::vector<Vector3d> v;
  std::vector<std::array<int, 3>> t;
  std::vector<Eigen::Vector4d> plane;  // per triangle: n (unnormalised) and n . a
};

void check_embree(RTCDevice device, const char* what) {
  const RTCError e = rtcGetDeviceError(device);
  if (e != RTC_ERROR_NONE) {
    throw std::runtime_error(std::string("Embree: ") + what + " failed with error " +
                             std::to_string(static_cast<int>(e)));
  }
}

unsigned attach(RTCDevice device, RTCScene scene, const Mesh& m) {
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.v.size()));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), m.t.size()));
  check_embree(device, "allocating geometry buffers");
  for (std::size_t i = 0; i < m.v.size(); ++i) {
    for (int k = 0; k < 3; ++k)
      vb[3 * i + static_cast<std::size_t>(k)] = static_cast<float>(m.v[i][k]);
  }
  for (std::size_t i = 0; i < m.t.size(); ++i) {
    for (int k = 0; k < 3; ++k)
      ib[3 * i + static_cast<std::size_t>(k)] =
          static_cast<unsigned>(m.t[i][static_cast<std::size_t>(k)]);
  }
  rtcCommitGeometry(g);
  const unsigned id = rtcAttachGeometry(scene, g);
  rtcReleaseGeometry(g);
  return id;
}

RTCScene new_scene(RTCDevice device) {
  RTCScene s = rtcNewScene(device);
  rtcSetSceneFlags(s, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_HIGH);
  return s;
}

// Exact ray parameter of the hit on triangle `prim` in double precision, or `fallback` if the
// ray runs (nearly) along the triangle's plane.
double refine(const Vector3d& o, const Vector3d& d, const Mesh& m, unsigned prim, double fallback) {
  const Eigen::Vector4d& pl = m.plane[prim];
  const Vector3d n = pl.head<3>();
  const double dn = d.dot(n);
  if (std::abs(dn) <= 1e-9 * d.norm() * n.norm()) return fallback;
  const double t = (pl.w() - n.dot(o)) / dn;
  return std::abs(t - fallback) <= 1e-3 * (1.0 + fallback) ? t : fallback;
}

// The floor (z = 0, |x|, |y| <= half_extent) is a plane: hit analytically, exactly.
double floor_hit(const Vector3d& o, const Vector3d& d, double half_extent) {
  if (d.z() == 0.0) return kInf;
  const double t = -o.z() / d.z();
  if (!(t > 0.0)) return kInf;
  const Vector3d p = o + t * d;
  return (std::abs(p.x()) <= half_extent && std::abs(p.y()) <= half_extent) ? t : kInf;
}

}  // namespace

struct EmbreeScene::Impl {
  RTCDevice device = nullptr;
  RTCScene all = nullptr;              // every obstacle; geomID indexes `meshes`
  std::vector<RTCScene> per_obstacle;  // one per obstacle, for parity (inside) tests
  std::vector<Mesh> meshes;            // the obstacles
  double floor_half_extent = 0.0;
  Eigen::AlignedBox3d bounds;  // all obstacle geometry, slightly grown
  int triangles = 0;

  ~Impl() {
    for (RTCScene s : per_obstacle) rtcReleaseScene(s);
    if (all) rtcReleaseScene(all);
    if (device) rtcReleaseDevice(device);
  }

  const Mesh& mesh(unsigned geom) const { return meshes[geom]; }

  // Closest-point query callback: exact closest point on the triangle, shrinking the radius.
  struct PointQuery {
    const Impl* self;
    Vector3d p;
    double best = kInf;
    Vector3d q = Vector3d::Zero();
    unsigned geom = RTC_INVALID_GEOMETRY_ID;
  };
  static bool point_callback(RTCPointQueryFunctionArguments* args) {
    auto* pq = static_cast<PointQuery*>(args->userPtr);
    const Mesh& m = pq->self->mesh(args->geomID);
    const auto& tri = m.t[args->primID];
    const Vector3d q = geometry::core::closest_point_on_triangle(
        pq->p, m.v[static_cast<std::size_t>(tri[0])], m.v[static_cast<std::size_t>(tri[1])],
        m.v[static_cast<std::size_t>(tri[2])]);
    const double d = (q - pq->p).norm();
    if (d >= pq->best) return false;
    pq->best = d;
    pq->q = q;
    pq->geom = args->geomID;
    // Round up so that no triangle nearer than d is culled by the float radius.
    args->query->radius =
        std::nextafter(static_cast<float>(d), std::numeric_limits<float>::infinity());
    return true;
  }

  // SSV query: the query point is the core's centroid and the radius best + extent bounds every
  // triangle that could be nearer to the core than the best so far.
  struct SsvQuery {
    const Impl* self;
    geometry::Ssv core;
    double extent;
    double best = kInf;
    Vector3d p_core = Vector3d::Zero();
    Vector3d q = Vector3d::Zero();
    unsigned geom = RTC_INVALID_GEOMETRY_ID;
  };
  static bool ssv_callback(RTCPointQueryFunctionArguments* args) {
    auto* sq = static_cast<SsvQuery*>(args->userPtr);
    const Mesh& m = sq->self->mesh(args->geomID);
    const auto& tri = m.t[args->primID];
    const geometry::SsvDistance d = geometry::distance(
        sq->core, geometry::Ssv::triangle(m.v[static_cast<std::size_t>(tri[0])],
                                          m.v[static_cast<std::size_t>(tri[1])],
                                          m.v[static_cast<std::size_t>(tri[2])], 0.0));
    if (d.core_distance >= sq->best) return false;
    sq->best = d.core_distance;
    sq->p_core = d.p_core_A;
    sq->q = d.p_core_B;
    sq->geom = args->geomID;
    args->query->radius = std::nextafter(static_cast<float>(sq->best + sq->extent),
                                         std::numeric_limits<float>::infinity());
    return true;
  }

  // An unbounded rtcPointQuery from `center`; the callback shrinks the radius as it finds
  // nearer triangles.
  void point_query(const Vector3d& center, RTCPointQueryFunction callback, void* user) const {
    RTCPointQuery q;
    q.x = static_cast<float>(center.x());
    q.y = static_cast<float>(center.y());
    q.z = static_cast<float>(center.z());
    q.time = 0.0f;
    q.radius = std::numeric_limits<float>::infinity();
    RTCPointQueryContext ctx;
    rtcInitPointQueryContext(&ctx);
    rtcPointQuery(all, &q, &ctx, callback, user);
  }

  // Ray parity: is p inside obstacle mesh `geom` (closed)?
  bool inside(unsigned geom, const Vector3d& p) const {
    return internal::inside_by_ray_parity(per_obstacle[geom], p);
  }
};

EmbreeScene::EmbreeScene(const Scene& scene, double time) : impl_(std::make_unique<Impl>()) {
  Impl& im = *impl_;
  im.device = rtcNewDevice("threads=1");
  if (!im.device) throw std::runtime_error("Embree: rtcNewDevice failed");
  im.all = new_scene(im.device);
  im.floor_half_extent = scene.floor_half_extent;
  for (const auto& o : scene.obstacles) {
    geometry::TriangleMesh m = o.mesh_W(time);
    if (m.triangles.empty()) {
      throw std::invalid_argument("EmbreeScene: obstacle " + std::to_string(o.id) +
                                  " has an empty mesh");
    }
    Mesh mesh{o.id, std::move(m.vertices), std::move(m.triangles), {}};
    for (const auto& tri : mesh.t) {
      const Vector3d& a = mesh.v[static_cast<std::size_t>(tri[0])];
      const Vector3d n = (mesh.v[static_cast<std::size_t>(tri[1])] - a)
                             .cross(mesh.v[static_cast<std::size_t>(tri[2])] - a);
      mesh.plane.emplace_back(n.x(), n.y(), n.z(), n.dot(a));
    }
    im.meshes.push_back(std::move(mesh));
  }
  for (const Mesh& m : im.meshes) {
    for (const Vector3d& v : m.v) im.bounds.extend(v);
    attach(im.device, im.all, m);
    im.triangles += static_cast<int>(m.t.size());
    RTCScene s = new_scene(im.device);
    attach(im.device, s, m);
    rtcCommitScene(s);
    im.per_obstacle.push_back(s);
  }
  if (!im.bounds.isEmpty()) {
    const Vector3d grow = Vector3d::Constant(1e-6 * (1.0 + im.bounds.sizes().norm()));
    im.bounds = Eigen::AlignedBox3d(im.bounds.min() - grow, im.bounds.max() + grow);
  }
  rtcCommitScene(im.all);
  check_embree(im.device, "building the scene");
}

EmbreeScene::~EmbreeScene() = default;
EmbreeScene::EmbreeScene(EmbreeScene&&) noexcept = default;
EmbreeScene& EmbreeScene::operator=(EmbreeScene&&) noexcept = default;

int EmbreeScene::triangle_count() const { return impl_->triangles; }

DepthImage EmbreeScene::render(const Intrinsics& K, const Eigen::Isometry3d& X_WC,
                               std::vector<int>* labels, std::vector<float>* cos_incidence) const {
  K.validate();
  DepthImage img(K.width, K.height);
  if (labels) labels->assign(img.depth_m.size(), kMiss);
  if (cos_incidence) cos_incidence->assign(img.depth_m.size(), 0.0f);
  const Eigen::Matrix3d R = X_WC.linear();
  const Vector3d o = X_WC.translation();
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  const bool obstacles = !impl_->meshes.empty();
  // Normalised image coordinates, once per column and row.
  std::vector<double> xs(static_cast<std::size_t>(K.width)), ys(static_cast<std::size_t>(K.height));
  for (int u = 0; u < K.width; ++u) xs[static_cast<std::size_t>(u)] = (u - K.cx) / K.fx;
  for (int v = 0; v < K.height; ++v) ys[static_cast<std::size_t>(v)] = (v - K.cy) / K.fy;
  // The pixel rectangle that the obstacles' bounds project into (convex: within the projected
  // corners' bounding rectangle); the whole image if a corner is behind the camera.
  double u_lo = -kInf, u_hi = kInf, v_lo = -kInf, v_hi = kInf;
  if (obstacles) {
    const Eigen::Isometry3d X_CW = X_WC.inverse();
    bool all_in_front = true;
    double ul = kInf, uh = -kInf, vl = kInf, vh = -kInf;
    for (int c = 0; c < 8; ++c) {
      const Vector3d p_C =
          X_CW * impl_->bounds.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
      if (p_C.z() <= 1e-6) {
        all_in_front = false;
        break;
      }
      const double u = K.fx * p_C.x() / p_C.z() + K.cx, v = K.fy * p_C.y() / p_C.z() + K.cy;
      ul = std::min(ul, u);
      uh = std::max(uh, u);
      vl = std::min(vl, v);
      vh = std::max(vh, v);
    }
    if (all_in_front) {
      u_lo = ul - 1.0;
      u_hi = uh + 1.0;
      v_lo = vl - 1.0;
      v_hi = vh + 1.0;
    }
  }
  const Vector3d r0 = R.col(0), r1 = R.col(1), r2 = R.col(2);
  alignas(64) int valid[16];
  alignas(64) RTCRayHit16 rh;
  double floor_t[16];
  Vector3d dirs[16];
  for (int v0 = 0; v0 < K.height; v0 += 4) {
    for (int u0 = 0; u0 < K.width; u0 += 4) {
      // Only tiles over the obstacles' projected bounds go to Embree.
      const bool tile_may_hit =
          obstacles && u0 + 3 >= u_lo && u0 <= u_hi && v0 + 3 >= v_lo && v0 <= v_hi;
      bool any = false;
      for (int k = 0; k < 16; ++k) {
        const int u = u0 + (k & 3), v = v0 + (k >> 2);
        const bool inside_image = u < K.width && v < K.height;
        valid[k] = inside_image && tile_may_hit ? -1 : 0;
        rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        if (!inside_image) continue;
        // z-depth is the ray parameter: the camera-frame direction has z = 1.
        const Vector3d d =
            r0 * xs[static_cast<std::size_t>(u)] + r1 * ys[static_cast<std::size_t>(v)] + r2;
        dirs[k] = d;
        floor_t[k] = floor_hit(o, d, impl_->floor_half_extent);
        any = any || valid[k];
        if (!valid[k]) continue;
        rh.ray.org_x[k] = static_cast<float>(o.x());
        rh.ray.org_y[k] = static_cast<float>(o.y());
        rh.ray.org_z[k] = static_cast<float>(o.z());
        rh.ray.dir_x[k] = static_cast<float>(d.x());
        rh.ray.dir_y[k] = static_cast<float>(d.y());
        rh.ray.dir_z[k] = static_cast<float>(d.z());
        rh.ray.tnear[k] = 0.0f;
        // Only obstacles nearer than the floor matter (slightly beyond it, for float).
        rh.ray.tfar[k] = std::isfinite(floor_t[k]) ? static_cast<float>(floor_t[k] * (1.0 + 1e-6))
                                                   : std::numeric_limits<float>::infinity();
        rh.ray.time[k] = 0.0f;
        rh.ray.mask[k] = 0xFFFFFFFFu;
        rh.ray.id[k] = 0;
        rh.ray.flags[k] = 0;
        rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
      }
      if (any) rtcIntersect16(valid, impl_->all, &ctx, &rh);
      for (int k = 0; k < 16; ++k) {
        const int u = u0 + (k & 3), v = v0 + (k >> 2);
        if (u >= K.width || v >= K.height) continue;
        const std::size_t i = static_cast<std::size_t>(v) * K.width + u;
        const Vector3d& d = dirs[k];
        double t = floor_t[k];
        int label = kFloor;
        Vector3d n = Vector3d::UnitZ();
        if (valid[k] && rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID) {
          const Mesh& m = impl_->mesh(rh.hit.geomID[k]);
          const double t_obstacle = refine(o, d, m, rh.hit.primID[k], rh.ray.tfar[k]);
          if (t_obstacle <= t) {
            t = t_obstacle;
            label = m.label;
            n = m.plane[rh.hit.primID[k]].head<3>();
          }
        }
        if (!std::isfinite(t)) continue;
        img.depth_m[i] = static_cast<float>(t);
        if (labels) (*labels)[i] = label;
        if (cos_incidence) {
          (*cos_incidence)[i] = static_cast<float>(std::abs(n.dot(d)) / (n.norm() * d.norm()));
        }
      }
    }
  }
  return img;
}

double EmbreeScene::cast(const Vector3d& p_W, const Vector3d& d_W, double max_t, int* label) const {
  const Vector3d d = d_W.normalized();
  double t = floor_hit(p_W, d, impl_->floor_half_extent);
  int hit_label = std::isfinite(t) ? kFloor : kMiss;
  if (!impl_->meshes.empty()) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh{};
    rh.ray.org_x = static_cast<float>(p_W.x());
    rh.ray.org_y = static_cast<float>(p_W.y());
    rh.ray.org_z = static_cast<float>(p_W.z());
    rh.ray.dir_x = static_cast<float>(d.x());
    rh.ray.dir_y = static_cast<float>(d.y());
    rh.ray.dir_z = static_cast<float>(d.z());
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = static_cast<float>(std::min({max_t, t * (1.0 + 1e-6), 1e30}));
    rh.ray.mask = 0xFFFFFFFFu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(impl_->all, &ctx, &rh);
    if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
      const Mesh& m = impl_->mesh(rh.hit.geomID);
      const double t_obstacle = refine(p_W, d, m, rh.hit.primID, rh.ray.tfar);
      if (t_obstacle <= t) {
        t = t_obstacle;
        hit_label = m.label;
      }
    }
  }
  if (t > max_t) {
    t = kInf;
    hit_label = kMiss;
  }
  if (label) *label = hit_label;
  return t;
}

EmbreeScene::Closest EmbreeScene::closest_point(const Vector3d& p_W) const {
  Closest out;
  if (impl_->meshes.empty()) {
    out.distance = kInf;
    return out;
  }
  Impl::PointQuery pq{impl_.get(), p_W};
  impl_->point_query(p_W, &Impl::point_callback, &pq);
  out.p_W = pq.q;
  out.obstacle_id = impl_->mesh(pq.geom).label;
  out.distance = impl_->inside(pq.geom, p_W) ? -pq.best : pq.best;
  return out;
}

EmbreeScene::Closest EmbreeScene::closest_to_ssv(const geometry::Ssv& ssv_W) const {
  Closest out;
  if (impl_->meshes.empty()) {
    out.distance = kInf;
    return out;
  }
  const Vector3d c = ssv_W.centroid();
  double extent = 0.0;
  for (int i = 0; i < ssv_W.vertex_count(); ++i)
    extent = std::max(extent, (ssv_W.vertex(i) - c).norm());
  Impl::SsvQuery sq{impl_.get(), ssv_W.with_radius(0.0), extent};
  impl_->point_query(c, &Impl::ssv_callback, &sq);
  out.p_W = sq.q;
  out.obstacle_id = impl_->mesh(sq.geom).label;
  const bool in = sq.best == 0.0 || impl_->inside(sq.geom, sq.p_core);
  out.distance = (in ? -sq.best : sq.best) - ssv_W.radius();
  return out;
}

EmbreeScene::Closest EmbreeScene::closest_to_mesh(const geometry::TriangleMesh& mesh_W) const {
  Closest best;
  best.distance = kInf;
  for (const auto& [a, b, c] : mesh_W.triangles) {
    const Closest d = closest_to_ssv(geometry::Ssv::triangle(
        mesh_W.vertices[static_cast<std::size_t>(a)], mesh_W.vertices[static_cast<std::size_t>(b)],
        mesh_W.vertices[static_cast<std::size_t>(c)], 0.0));
    if (d.distance < best.distance) best = d;
  }
  return best;
}

std::vector<Vector3d> EmbreeScene::surface_samples(int id, double per_m2, unsigned seed) const {
  for (const Mesh& m : impl_->meshes) {
    if (m.label != id) continue;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Vector3d> out;
    for (const auto& t : m.t) {
      const Vector3d& a = m.v[static_cast<std::size_t>(t[0])];
      const Vector3d& b = m.v[static_cast<std::size_t>(t[1])];
      const Vector3d& c = m.v[static_cast<std::size_t>(t[2])];
      const double area = 0.5 * (b - a).cross(c - a).norm();
      const int n = std::max(1, static_cast<int>(std::lround(area * per_m2)));
      for (int i = 0; i < n; ++i) {
        const double r1 = std::sqrt(u(rng)), r2 = u(rng);
        out.push_back(a * (1 - r1) + b * (r1 * (1 - r2)) + c * (r1 * r2));
      }
    }
    return out;
  }
  throw std::out_of_range("EmbreeScene::surface_samples: no obstacle with id " +
                          std::to_string(id));
}

std::vector<Vector3d> EmbreeScene::visible(const std::vector<Vector3d>& samples_W,
                                           const Intrinsics& K, const Eigen::Isometry3d& X_WC,
                                           double tolerance) const {
  const Eigen::Isometry3d X_CW = X_WC.inverse();
  const Vector3d c = X_WC.translation();
  std::vector<Vector3d> out;
  for (const Vector3d& p : samples_W) {
    const Vector3d p_C = X_CW * p;
    if (p_C.z() <= 1e-9) continue;
    const double u = K.fx * p_C.x() / p_C.z() + K.cx;
    const double v = K.fy * p_C.y() / p_C.z() + K.cy;
    if (u < -0.5 || v < -0.5 || u >= K.width - 0.5 || v >= K.height - 0.5) continue;
    const double range = (p - c).norm();
    if (cast(c, p - c, range + 1.0) >= range - tolerance) out.push_back(p);
  }
  return out;
}

}  // namespace hurdle::datasets
