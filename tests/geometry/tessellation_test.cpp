#include <filesystem>
#include <fstream>
#include <map>

#include "geometry/distance.hpp"
#include "geometry/tessellation.hpp"
#include "tests/geometry/test_util.hpp"

namespace hurdle::geometry {
namespace {

using Eigen::Vector3d;

double triangle_area(const Ssv& s) {
  if (s.type() != SsvType::kTriangle) return 0.0;
  return 0.5 * (s.vertex(1) - s.vertex(0)).cross(s.vertex(2) - s.vertex(0)).norm();
}

double core_perimeter(const Ssv& s) {
  if (s.type() == SsvType::kPoint) return 0.0;
  if (s.type() == SsvType::kLine) return 2.0 * (s.vertex(1) - s.vertex(0)).norm();
  return (s.vertex(1) - s.vertex(0)).norm() + (s.vertex(2) - s.vertex(1)).norm() +
         (s.vertex(0) - s.vertex(2)).norm();
}

// Steiner's formula for a flat convex core grown by r: V = 2 A r + (pi/2) P r^2 + 4/3 pi r^3,
// surface S = 2 A + pi P r + 4 pi r^2 (P: perimeter; a segment counts twice its length).
double true_volume(const Ssv& s) {
  const double r = s.radius();
  return 2 * triangle_area(s) * r + M_PI / 2 * core_perimeter(s) * r * r +
         4.0 / 3 * M_PI * r * r * r;
}
double true_area(const Ssv& s) {
  const double r = s.radius();
  return 2 * triangle_area(s) + M_PI * core_perimeter(s) * r + 4 * M_PI * r * r;
}

TEST(Tessellation, ClosedOutwardAndWithinTheStatedDeviation) {
  test::Random rnd(77);
  for (int k = 0; k < 60; ++k) {
    const SsvType type = static_cast<SsvType>(k % 3);
    const Ssv s = test::random_ssv(rnd, type, rnd.in_ball(3.0), rnd.uniform(0.05, 1.0))
                      .with_radius(rnd.uniform(0.01, 0.3));
    const double wanted = s.radius() * rnd.uniform(0.001, 0.05);
    const SsvMesh m = tessellate(s, wanted);
    SCOPED_TRACE(describe(s));
    EXPECT_LE(m.max_deviation, wanted);
    // Closed and consistently wound: every directed edge once, its reverse once.
    std::map<std::pair<int, int>, int> edges;
    for (const auto& [a, b, c] : m.mesh.triangles) {
      ++edges[{a, b}];
      ++edges[{b, c}];
      ++edges[{c, a}];
    }
    for (const auto& [e, n] : edges) {
      ASSERT_EQ(n, 1);
      ASSERT_EQ(edges.count({e.second, e.first}), 1u);
    }
    // Vertices on the surface; facet points inside and within the deviation of it.
    for (const Vector3d& v : m.mesh.vertices) {
      ASSERT_NEAR(test::naive_core_distance(v, s), s.radius(), 1e-9);
    }
    double worst = 0.0;
    for (const auto& [a, b, c] : m.mesh.triangles) {
      const Vector3d& p = m.mesh.vertices[static_cast<std::size_t>(a)];
      const Vector3d& q = m.mesh.vertices[static_cast<std::size_t>(b)];
      const Vector3d& r = m.mesh.vertices[static_cast<std::size_t>(c)];
      for (double u : {0.2, 1.0 / 3, 0.5}) {
        for (double v : {0.2, 1.0 / 3, 0.5}) {
          if (u + v > 1) continue;
          const Vector3d x = p + (q - p) * u + (r - p) * v;
          const double depth = s.radius() - test::naive_core_distance(x, s);
          ASSERT_GE(depth, -1e-9);  // inside
          worst = std::max(worst, depth);
        }
      }
    }
    EXPECT_LE(worst, m.max_deviation + 1e-9);
    // Volume: below the true one, by at most deviation times surface area.
    const double v = m.mesh.volume();
    EXPECT_LE(v, true_volume(s) * (1 + 1e-9));
    EXPECT_GE(v, true_volume(s) - m.max_deviation * true_area(s) - 1e-12);
  }
}

TEST(Tessellation, RejectsBadDeviationAndWritesPly) {
  const Ssv s = Ssv::line({0, 0, 0}, {1, 0, 0}, 0.1);
  EXPECT_THROW(tessellate(s, 0.0), std::invalid_argument);
  EXPECT_THROW(tessellate(s, std::nan("")), std::invalid_argument);
  EXPECT_THROW(tessellate(s, 1e-12), std::invalid_argument);  // needs more than level 7
  const SsvMesh m = tessellate(s, 1e-3);
  const auto path = std::filesystem::temp_directory_path() / "hurdle_tessellation_test.ply";
  write_ply(path, m.mesh);
  std::ifstream f(path);
  std::string line;
  int vertices = -1, faces = -1;
  while (std::getline(f, line) && line != "end_header") {
    if (line.rfind("element vertex ", 0) == 0) vertices = std::stoi(line.substr(15));
    if (line.rfind("element face ", 0) == 0) faces = std::stoi(line.substr(13));
  }
  EXPECT_EQ(vertices, static_cast<int>(m.mesh.vertices.size()));
  EXPECT_EQ(faces, static_cast<int>(m.mesh.triangles.size()));
  std::filesystem::remove(path);
  EXPECT_THROW(write_ply("/nonexistent/dir/x.ply", m.mesh), std::runtime_error);
}

}  // namespace
}  // namespace hurdle::geometry
