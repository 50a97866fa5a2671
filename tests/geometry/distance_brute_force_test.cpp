// Cross-checks every pair type of the exact SSV distance against independent references on
// 10,000 seeded random pairs each: a dense sampling of both cores, a separating-plane optimality
// certificate, witnesses on the cores, and symmetry.

#include <map>

#include "geometry/distance.hpp"
#include "tests/geometry/test_util.hpp"

namespace hurdle::geometry {
namespace {

using test::Random;

struct PairCase {
  SsvType a;
  SsvType b;
  const char* name;
};

class BruteForce : public ::testing::TestWithParam<PairCase> {};

constexpr int kPairs = 10000;

// Samples per segment / subdivisions per triangle side (231 samples per triangle).
int sample_resolution(const Ssv& s) { return s.type() == SsvType::kLine ? 200 : 20; }

TEST_P(BruteForce, MatchesSampledCoresAndOptimalityCertificate) {
  const PairCase pc = GetParam();
  Random rnd(20261213u + static_cast<unsigned>(pc.a) * 7u + static_cast<unsigned>(pc.b) * 13u);
  std::map<std::string, int> kinds;
  int certified = 0;
  for (int k = 0; k < kPairs; ++k) {
    std::string kind;
    const auto [a, b] = test::random_pair(rnd, pc.a, pc.b, &kind);
    ++kinds[kind];
    SCOPED_TRACE(::testing::Message() << pc.name << " case " << k << " (" << kind << "): A "
                                      << describe(a) << ", B " << describe(b));
    const double scale = 1.0 + std::max(test::core_scale(a), test::core_scale(b));
    const double tol = 1e-9 * scale;

    const SsvDistance d = distance(a, b);
    ASSERT_TRUE(std::isfinite(d.distance) && d.p_core_A.allFinite() && d.p_core_B.allFinite() &&
                d.p_surface_A.allFinite() && d.p_surface_B.allFinite() && d.n_BA.allFinite());
    ASSERT_NEAR(d.n_BA.norm(), 1.0, 1e-12);
    ASSERT_NEAR(d.distance, d.core_distance - a.radius() - b.radius(),
                1e-15 * (1 + std::abs(d.distance)) + 1e-15);

    // Witnesses lie on their cores, and their distance is the core distance.
    ASSERT_LE(test::naive_core_distance(d.p_core_A, a), tol);
    ASSERT_LE(test::naive_core_distance(d.p_core_B, b), tol);
    ASSERT_NEAR((d.p_core_A - d.p_core_B).norm(), d.core_distance, tol);
    // Surface witnesses are at the radius from the cores along n.
    ASSERT_NEAR((d.p_surface_A - d.p_core_A).norm(), a.radius(), tol);
    ASSERT_NEAR((d.p_surface_B - d.p_core_B).norm(), b.radius(), tol);

    // Symmetry.
    const SsvDistance r = distance(b, a);
    ASSERT_NEAR(r.distance, d.distance, tol);
    if (d.core_distance > 1e-6) {
      ASSERT_LE((r.n_BA + d.n_BA).norm(), 1e-6);
    }

    // Dense sampling: the true distance lies in [sampled - hA - hB, sampled].
    const auto sa = test::sample_core(a, sample_resolution(a));
    const auto sb = test::sample_core(b, sample_resolution(b));
    double sampled2 = std::numeric_limits<double>::infinity();
    for (const auto& p : sa.points) {
      for (const auto& q : sb.points) sampled2 = std::min(sampled2, (p - q).squaredNorm());
    }
    const double sampled = std::sqrt(sampled2);
    ASSERT_LE(d.core_distance, sampled + tol);
    ASSERT_LE(sampled, d.core_distance + sa.covering_radius + sb.covering_radius + tol);

    // Optimality certificate (exact, no sampling error): the plane through the witnesses with
    // normal n supports both cores, A on its side and B on the other. With the witnesses on the
    // cores this proves that no closer pair exists.
    if (d.core_distance > 1e-6 * scale) {
      for (int i = 0; i < a.vertex_count(); ++i) {
        ASSERT_GE(d.n_BA.dot(a.vertex(i) - d.p_core_A), -tol) << "vertex " << i << " of A";
      }
      for (int i = 0; i < b.vertex_count(); ++i) {
        ASSERT_LE(d.n_BA.dot(b.vertex(i) - d.p_core_B), tol) << "vertex " << i << " of B";
      }
      ++certified;
    }
  }
  // The forced special cases really occurred.
  std::string seen;
  for (const auto& [kind, n] : kinds) seen += kind + "=" + std::to_string(n) + " ";
  RecordProperty("kinds", seen);
  EXPECT_GT(certified, kPairs / 4) << seen;
  EXPECT_GT(kinds["generic"], kPairs / 4) << seen;
  if (pc.a == pc.b) {
    EXPECT_GT(kinds["identical"], 100) << seen;
  }
  if (pc.a != SsvType::kPoint && pc.b != SsvType::kPoint) {
    EXPECT_GT(kinds.size(), 3u) << seen;
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllPairs, BruteForce,
    ::testing::Values(PairCase{SsvType::kPoint, SsvType::kPoint, "point_point"},
                      PairCase{SsvType::kPoint, SsvType::kLine, "point_line"},
                      PairCase{SsvType::kPoint, SsvType::kTriangle, "point_triangle"},
                      PairCase{SsvType::kLine, SsvType::kLine, "line_line"},
                      PairCase{SsvType::kLine, SsvType::kTriangle, "line_triangle"},
                      PairCase{SsvType::kTriangle, SsvType::kTriangle, "triangle_triangle"},
                      // the swapped orders go through the dispatch's other branches
                      PairCase{SsvType::kLine, SsvType::kPoint, "line_point"},
                      PairCase{SsvType::kTriangle, SsvType::kPoint, "triangle_point"},
                      PairCase{SsvType::kTriangle, SsvType::kLine, "triangle_line"}),
    [](const ::testing::TestParamInfo<PairCase>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace hurdle::geometry
