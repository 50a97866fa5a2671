#include "geometry/tessellation.hpp"

#include <cmath>
#include <deque>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "geometry/distance.hpp"

namespace hurdle::geometry {
namespace {

using Eigen::Vector3d;

constexpr int kMaxLevel = 7;

struct UnitSphere {
  TriangleMesh mesh;
  double chord_deviation;  // 1 - least distance of a facet from the centre
};

UnitSphere icosahedron() {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  UnitSphere s;
  s.mesh.vertices = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                     {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (auto& v : s.mesh.vertices) v.normalize();
  s.mesh.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                      {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                      {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                      {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  return s;
}

UnitSphere subdivide(const UnitSphere& in) {
  UnitSphere out;
  out.mesh.vertices = in.mesh.vertices;
  std::map<std::pair<int, int>, int> midpoints;
  auto midpoint = [&](int a, int b) {
    const auto key = std::minmax(a, b);
    auto [it, inserted] = midpoints.try_emplace(key, static_cast<int>(out.mesh.vertices.size()));
    if (inserted) {
      out.mesh.vertices.push_back((in.mesh.vertices[static_cast<std::size_t>(a)] +
                                   in.mesh.vertices[static_cast<std::size_t>(b)])
                                      .normalized());
    }
    return it->second;
  };
  for (const auto& [a, b, c] : in.mesh.triangles) {
    const int ab = midpoint(a, b);
    const int bc = midpoint(b, c);
    const int ca = midpoint(c, a);
    out.mesh.triangles.push_back({a, ab, ca});
    out.mesh.triangles.push_back({b, bc, ab});
    out.mesh.triangles.push_back({c, ca, bc});
    out.mesh.triangles.push_back({ab, bc, ca});
  }
  return out;
}

// 1 - (least distance of a facet from the centre): the sphere's own chord deviation.
double chord_deviation(const TriangleMesh& m) {
  double least = 1.0;
  for (const auto& [a, b, c] : m.triangles) {
    const Vector3d q = core::closest_point_on_triangle(
        Vector3d::Zero(), m.vertices[static_cast<std::size_t>(a)],
        m.vertices[static_cast<std::size_t>(b)], m.vertices[static_cast<std::size_t>(c)]);
    least = std::min(least, q.norm());
  }
  return 1.0 - least;
}

// Geodesic spheres by level, each built on first use (a deque keeps references stable).
const UnitSphere& unit_sphere(int level) {
  static std::mutex mutex;
  static std::deque<UnitSphere> levels;
  const std::lock_guard<std::mutex> lock(mutex);
  while (static_cast<int>(levels.size()) <= level) {
    levels.push_back(levels.empty() ? icosahedron() : subdivide(levels.back()));
    levels.back().chord_deviation = chord_deviation(levels.back().mesh);
  }
  return levels[static_cast<std::size_t>(level)];
}

Vector3d support_vertex(const Ssv& ssv, const Vector3d& u) {
  int best = 0;
  double best_h = ssv.vertex(0).dot(u);
  for (int i = 1; i < ssv.vertex_count(); ++i) {
    const double h = ssv.vertex(i).dot(u);
    if (h > best_h) {
      best_h = h;
      best = i;
    }
  }
  return ssv.vertex(best);
}

}  // namespace

void TriangleMesh::append(const TriangleMesh& other) {
  const int offset = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const auto& [a, b, c] : other.triangles)
    triangles.push_back({a + offset, b + offset, c + offset});
}

double TriangleMesh::volume() const {
  double six_v = 0.0;
  for (const auto& [a, b, c] : triangles) {
    six_v += vertices[static_cast<std::size_t>(a)].dot(
        vertices[static_cast<std::size_t>(b)].cross(vertices[static_cast<std::size_t>(c)]));
  }
  return six_v / 6.0;
}

namespace {

// The mesh of `ssv` on the geodesic sphere of `level`, with its exact deviation: facets lie
// inside the convex SSV, so a facet's largest depth below the surface is r minus the least
// distance of the facet to the core, which the exact triangle distance gives.
SsvMesh support_mapped(const Ssv& ssv, int level) {
  const UnitSphere& sphere = unit_sphere(level);
  SsvMesh out;
  out.mesh.triangles = sphere.mesh.triangles;
  out.mesh.vertices.reserve(sphere.mesh.vertices.size());
  for (const Vector3d& u : sphere.mesh.vertices) {
    out.mesh.vertices.push_back(support_vertex(ssv, u) + ssv.radius() * u);
  }
  const Ssv core = ssv.with_radius(0.0);
  out.max_deviation = 0.0;
  for (const auto& [a, b, c] : out.mesh.triangles) {
    const Ssv facet = Ssv::triangle(out.mesh.vertices[static_cast<std::size_t>(a)],
                                    out.mesh.vertices[static_cast<std::size_t>(b)],
                                    out.mesh.vertices[static_cast<std::size_t>(c)], 0.0);
    out.max_deviation =
        std::max(out.max_deviation, ssv.radius() - distance(facet, core).core_distance);
  }
  return out;
}

}  // namespace

SsvMesh tessellate(const Ssv& ssv, double max_deviation) {
  if (!(max_deviation > 0.0) || !std::isfinite(max_deviation)) {
    std::ostringstream s;
    s << "tessellate: max_deviation must be finite and > 0 m, got " << max_deviation;
    throw std::invalid_argument(s.str());
  }
  // Start at the level whose sphere chord deviation alone meets the request; go finer until the
  // exact deviation does.
  int level = 0;
  while (level < kMaxLevel && ssv.radius() * unit_sphere(level).chord_deviation > max_deviation) {
    ++level;
  }
  for (;; ++level) {
    SsvMesh out = support_mapped(ssv, level);
    if (out.max_deviation <= max_deviation) return out;
    if (level == kMaxLevel) {
      std::ostringstream s;
      s << "tessellate: max_deviation " << max_deviation << " m for " << describe(ssv)
        << " needs more than level " << kMaxLevel << " (reached " << out.max_deviation << " m)";
      throw std::invalid_argument(s.str());
    }
  }
}

void write_ply(const std::filesystem::path& path, const TriangleMesh& mesh) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("write_ply: cannot open '" + path.string() + "' for writing");
  f << "ply\nformat ascii 1.0\ncomment hurdle SSV mesh, metres\n"
    << "element vertex " << mesh.vertices.size() << "\nproperty double x\nproperty double y\n"
    << "property double z\nelement face " << mesh.triangles.size()
    << "\nproperty list uchar int vertex_indices\nend_header\n";
  f.precision(9);
  for (const auto& v : mesh.vertices) f << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const auto& [a, b, c] : mesh.triangles) f << "3 " << a << ' ' << b << ' ' << c << '\n';
  if (!f) throw std::runtime_error("write_ply: writing '" + path.string() + "' failed");
}

}  // namespace hurdle::geometry
