// Cross-checks the batched distances against the scalar distance() on 10,007 seeded random pairs
// per pair type and instruction set (parallel, collinear, touching, identical and zero-length
// cases forced in by test::random_pair, plus hand-made degenerate pairs; for point-triangle also
// points over the face, on edges and on vertices and degenerate triangles), odd batch sizes for
// the vector remainders, and the input checks.

#include <gmock/gmock.h>

#include "geometry/distance.hpp"
#include "geometry/distance_batch.hpp"
#include "tests/geometry/test_util.hpp"

namespace hurdle::geometry {
namespace {

using Eigen::Vector3d;
using test::Random;
using ::testing::HasSubstr;

constexpr int kPairs = 10007;  // not a multiple of any vector width

struct Batch {
  std::vector<Ssv> a, b;
};

// Random pairs of the types (ta, tb) plus degenerate ones: coincident points, zero-length
// segments (alone, coincident, on the other core), identical and crossing segments, a point on
// a segment. Those touching make the kernels take the scalar direction rule.
// Point-triangle pairs with the point placed relative to the triangle: over or on the face,
// exactly on an edge or a vertex, or in a vertex's or an edge's outer region.
std::pair<Ssv, Ssv> random_point_triangle(Random& rnd) {
  std::string kind;
  const Ssv t = test::random_pair(rnd, SsvType::kPoint, SsvType::kTriangle, &kind).second;
  const Vector3d &a = t.vertex(0), &b = t.vertex(1), &c = t.vertex(2);
  const double size = std::max(test::core_scale(t), 1e-3);
  const Vector3d n = t.planar() ? Vector3d((b - a).cross(c - a).normalized()) : rnd.unit();
  const double r = rnd.chance(0.1) ? 0.0 : rnd.uniform(0.0, size);
  const Vector3d v[3] = {a, b, c};
  const int e = rnd.integer(0, 2);
  Vector3d p;
  switch (rnd.integer(0, 5)) {
    case 0: {  // over the face (or on it)
      double u = rnd.uniform(0, 1), w = rnd.uniform(0, 1);
      if (u + w > 1) u = 1 - u, w = 1 - w;
      const double h = rnd.chance(0.3) ? 0.0 : rnd.uniform(-size, size);
      p = a + (b - a) * u + (c - a) * w + n * h;
      break;
    }
    case 1:  // exactly on an edge
      p = v[e] + (v[(e + 1) % 3] - v[e]) * rnd.uniform(0, 1);
      break;
    case 2:  // a vertex
      p = v[e];
      break;
    case 3:  // beyond a vertex, away from the triangle
      p = v[e] + (v[e] - (a + b + c) / 3.0) * rnd.uniform(0, 2) + n * rnd.uniform(-size, size);
      break;
    case 4: {  // beside an edge, in its outer region (or near it)
      const Vector3d m = v[e] + (v[(e + 1) % 3] - v[e]) * rnd.uniform(-0.2, 1.2);
      p = m + (m - v[(e + 2) % 3]) * rnd.uniform(0, 1) + n * rnd.uniform(-size, size);
      break;
    }
    default:  // anywhere near
      p = (a + b + c) / 3.0 + rnd.in_ball(2 * size);
  }
  return {Ssv::point(p, r), t};
}

Batch make_batch(SsvType ta, SsvType tb, int n, unsigned seed) {
  Random rnd(seed);
  Batch out;
  if (tb == SsvType::kTriangle) {
    const Vector3d o(1.5, -2.0, 0.25), x(0.3, 0.0, 0.0), y(0.0, 0.4, 0.0), z(0.0, 0.0, 0.2);
    const Ssv t = Ssv::triangle(o, o + x, o + y, 0.1);
    const std::pair<Ssv, Ssv> hand[] = {
        {Ssv::point(o, 0.1), t},                                              // on a vertex
        {Ssv::point(o + 0.5 * x, 0.0), t},                                    // on an edge
        {Ssv::point(o + 0.2 * x + 0.2 * y, 0.1), t},                          // on the face
        {Ssv::point(o + 0.2 * x + 0.2 * y + z, 0.1), t},                      // over the face
        {Ssv::point(o - x - y, 0.1), t},                                      // beyond a vertex
        {Ssv::point(o + x + y, 0.1), t},                                      // beside edge bc
        {Ssv::point(o + y, 0.0), Ssv::triangle(o, o, o, 0.1)},                // collapsed, touching
        {Ssv::point(o + y, 0.0), Ssv::triangle(o, o + x, o + 2.0 * x, 0.1)},  // collinear
        {Ssv::point(o + x, 0.0), Ssv::triangle(o, o + x, o + 2.0 * x, 0.1)},  // on collinear
        {Ssv::point(o + z, 0.0), Ssv::triangle(o, o + x, o + x, 0.1)},        // two coincident
    };
    for (const auto& [a, b] : hand) {
      if (static_cast<int>(out.a.size()) == n) break;
      out.a.push_back(a);
      out.b.push_back(b);
    }
    while (static_cast<int>(out.a.size()) < n) {
      std::string kind;
      auto [a, b] =
          rnd.chance(0.5) ? random_point_triangle(rnd) : test::random_pair(rnd, ta, tb, &kind);
      out.a.push_back(a);
      out.b.push_back(b);
    }
    return out;
  }
  auto make = [&](SsvType t, const Vector3d& p, const Vector3d& q, double r) {
    return t == SsvType::kPoint ? Ssv::point(p, r) : Ssv::line(p, q, r);
  };
  const Vector3d o(1.5, -2.0, 0.25), x(0.3, 0.0, 0.0), y(0.0, 0.4, 0.0);
  const std::pair<Ssv, Ssv> hand[] = {
      {make(ta, o, o, 0.1), make(tb, o, o, 0.2)},                  // coincident, zero length
      {make(ta, o, o + x, 0.1), make(tb, o, o + x, 0.0)},          // identical
      {make(ta, o - x, o + x, 0.0), make(tb, o - y, o + y, 0.1)},  // crossing at o
      {make(ta, o + 0.5 * x, o, 0.0), make(tb, o, o + x, 0.1)},    // A on B (or touching B)
      {make(ta, o + y, o + y, 0.1), make(tb, o, o + x, 0.1)},      // zero length beside B
      {make(ta, o + y, o + y + x, 0.1), make(tb, o, o + x, 0.1)},  // parallel
      {make(ta, o + x * 2.0, o + x * 3.0, 0.1), make(tb, o, o + x, 0.1)},  // collinear, apart
  };
  for (const auto& [a, b] : hand) {
    out.a.push_back(a);
    out.b.push_back(b);
  }
  while (static_cast<int>(out.a.size()) < n) {
    std::string kind;
    auto [a, b] = test::random_pair(rnd, ta, tb, &kind);
    out.a.push_back(a);
    out.b.push_back(b);
  }
  return out;
}

void run_batch(SsvType ta, SsvType tb, const SsvArrays& a, const SsvArrays& b,
               const BatchOutput& out, BatchIsa isa) {
  if (ta == SsvType::kPoint && tb == SsvType::kPoint) {
    point_point_distances(a.points(), b.points(), out, isa);
  } else if (ta == SsvType::kPoint && tb == SsvType::kTriangle) {
    point_triangle_distances(a.points(), b.triangles(), out, isa);
  } else if (ta == SsvType::kPoint) {
    point_line_distances(a.points(), b.lines(), out, isa);
  } else {
    line_line_distances(a.lines(), b.lines(), out, isa);
  }
}

struct Case {
  SsvType a, b;
  BatchIsa isa;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << to_string(c.a) << "-" << to_string(c.b) << " " << to_string(c.isa);
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  return std::string(to_string(info.param.a)) + "_" + to_string(info.param.b) + "_" +
         to_string(info.param.isa);
}

class BatchVsScalar : public ::testing::TestWithParam<Case> {};

TEST_P(BatchVsScalar, MatchesScalarDistanceOnRandomAndDegeneratePairs) {
  const Case c = GetParam();
  if (!batch_isa_supported(c.isa)) GTEST_SKIP() << to_string(c.isa) << " not supported here";
  const Batch in = make_batch(c.a, c.b, kPairs, 777u + static_cast<unsigned>(c.b) * 3u);
  SsvArrays a, b;
  a.assign(c.a, in.a);
  b.assign(c.b, in.b);
  BatchResults full, lean;
  full.resize(in.a.size(), true);
  lean.resize(in.a.size(), false);
  run_batch(c.a, c.b, a, b, full.view(), c.isa);
  run_batch(c.a, c.b, a, b, lean.view(), c.isa);

  // Point-triangle is checked bit for bit (the others to rounding, below).
  const bool exact = c.b == SsvType::kTriangle;
  int touching = 0, identical = 0, degenerate = 0;
  for (std::size_t i = 0; i < in.a.size(); ++i) {
    const SsvDistance d = distance(in.a[i], in.b[i]);
    SCOPED_TRACE(::testing::Message()
                 << "pair " << i << ": A " << describe(in.a[i]) << ", B " << describe(in.b[i]));
    const double scale = 1.0 + d.p_core_A.cwiseAbs().maxCoeff() + d.p_core_B.cwiseAbs().maxCoeff();
    const double tol = 1e-12 * scale;
    if (exact) {
      ASSERT_EQ(full.distance(i), d.distance);
      ASSERT_EQ(full.n_BA(i), d.n_BA);
      ASSERT_EQ(full.p_core_A(i), d.p_core_A);
      ASSERT_EQ(full.p_core_B(i), d.p_core_B);
      if (!in.b[i].planar()) ++degenerate;
    }
    ASSERT_NEAR(full.distance(i), d.distance, tol);
    ASSERT_LE((full.n_BA(i) - d.n_BA).norm(), 1e-12);
    ASSERT_LE((full.p_core_A(i) - d.p_core_A).norm(), tol);
    ASSERT_LE((full.p_core_B(i) - d.p_core_B).norm(), tol);
    // Without witnesses: the same numbers.
    ASSERT_EQ(lean.distance(i), full.distance(i));
    ASSERT_EQ(lean.n_BA(i), full.n_BA(i));
    if (d.core_distance <= kTouchingDistance) ++touching;
    if (full.distance(i) == d.distance && full.n_BA(i) == d.n_BA &&
        full.p_core_A(i) == d.p_core_A && full.p_core_B(i) == d.p_core_B) {
      ++identical;
    }
  }
  // The scalar direction rule for touching cores was exercised.
  EXPECT_GE(touching, 3);
  if (exact) {
    EXPECT_GE(degenerate, 3);  // and the degenerate-triangle path
  }
  std::printf("[ %s ] %zu pairs, %d with touching cores, %d bit-identical to distance()\n",
              case_name({c, 0}).c_str(), in.a.size(), touching, identical);
}

TEST_P(BatchVsScalar, EverySmallBatchSizeMatches) {
  const Case c = GetParam();
  if (!batch_isa_supported(c.isa)) GTEST_SKIP() << to_string(c.isa) << " not supported here";
  const Batch in = make_batch(c.a, c.b, 40, 99u);
  SsvArrays a, b;
  BatchResults out;
  for (std::size_t n = 0; n <= 40; ++n) {
    a.assign(c.a, std::span(in.a).first(n));
    b.assign(c.b, std::span(in.b).first(n));
    out.resize(n, true);
    run_batch(c.a, c.b, a, b, out.view(), c.isa);
    for (std::size_t i = 0; i < n; ++i) {
      const SsvDistance d = distance(in.a[i], in.b[i]);
      ASSERT_NEAR(out.distance(i), d.distance, 1e-12 * (1.0 + std::abs(d.distance)))
          << "size " << n << ", pair " << i;
      ASSERT_LE((out.n_BA(i) - d.n_BA).norm(), 1e-12) << "size " << n << ", pair " << i;
    }
  }
}

std::vector<Case> all_cases() {
  std::vector<Case> cases;
  for (BatchIsa isa : {BatchIsa::kBaseline, BatchIsa::kAvx2, BatchIsa::kAvx512}) {
    cases.push_back({SsvType::kPoint, SsvType::kPoint, isa});
    cases.push_back({SsvType::kPoint, SsvType::kLine, isa});
    cases.push_back({SsvType::kLine, SsvType::kLine, isa});
    cases.push_back({SsvType::kPoint, SsvType::kTriangle, isa});
  }
  return cases;
}

INSTANTIATE_TEST_SUITE_P(AllTypes, BatchVsScalar, ::testing::ValuesIn(all_cases()), case_name);

TEST(DistanceBatch, DefaultInstructionSetIsTheBestSupported) {
  const BatchIsa isa = batch_isa();
  EXPECT_TRUE(batch_isa_supported(isa));
  EXPECT_TRUE(batch_isa_supported(BatchIsa::kBaseline));
  for (BatchIsa better : {BatchIsa::kAvx2, BatchIsa::kAvx512}) {
    if (static_cast<int>(better) > static_cast<int>(isa)) {
      EXPECT_FALSE(batch_isa_supported(better));
    }
  }
  // The default overload gives what the explicit one does.
  const Batch in = make_batch(SsvType::kLine, SsvType::kLine, 100, 5u);
  SsvArrays a, b;
  a.assign(SsvType::kLine, in.a);
  b.assign(SsvType::kLine, in.b);
  BatchResults r1, r2;
  r1.resize(100, true);
  r2.resize(100, true);
  line_line_distances(a.lines(), b.lines(), r1.view());
  line_line_distances(a.lines(), b.lines(), r2.view(), isa);
  for (std::size_t i = 0; i < 100; ++i) EXPECT_EQ(r1.distance(i), r2.distance(i));
}

TEST(DistanceBatch, RejectsMismatchedSizesNamingTheSpan) {
  const Batch in = make_batch(SsvType::kPoint, SsvType::kLine, 8, 1u);
  SsvArrays a, b;
  a.assign(SsvType::kPoint, in.a);
  b.assign(SsvType::kLine, std::span(in.b).first(7));
  BatchResults out;
  out.resize(8, true);
  try {
    point_line_distances(a.points(), b.lines(), out.view());
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("point_line_distances: expected 8 elements in b.x0"));
    EXPECT_THAT(e.what(), HasSubstr("got 7"));
  }
  b.assign(SsvType::kLine, in.b);
  BatchOutput partial = out.view();
  partial.b_z = {};  // witnesses are all or nothing
  EXPECT_THROW(point_line_distances(a.points(), b.lines(), partial), std::invalid_argument);
  BatchOutput short_out = out.view();
  short_out.n_y = short_out.n_y.first(3);
  try {
    point_line_distances(a.points(), b.lines(), short_out);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("out.n_y"));
  }
}

TEST(DistanceBatch, PointTriangleRejectsMismatchedSizesNamingTheSpan) {
  const Batch in = make_batch(SsvType::kPoint, SsvType::kTriangle, 8, 2u);
  SsvArrays a, b;
  a.assign(SsvType::kPoint, in.a);
  b.assign(SsvType::kTriangle, in.b);
  BatchResults out;
  out.resize(8, false);
  TriangleBatch t = b.triangles();
  t.x2 = t.x2.first(7);
  try {
    point_triangle_distances(a.points(), t, out.view());
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("point_triangle_distances: expected 8 elements in b.x2"));
    EXPECT_THAT(e.what(), HasSubstr("got 7"));
  }
  t = b.triangles();
  t.r = {};
  try {
    point_triangle_distances(a.points(), t, out.view());
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("elements in b.r (a.size()), got 0"));
  }
  PointBatch p = a.points();
  p.z = p.z.first(5);
  try {
    point_triangle_distances(p, b.triangles(), out.view());
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("expected 8 elements in a.z"));
  }
  BatchOutput short_out = out.view();
  short_out.distance = short_out.distance.first(3);
  try {
    point_triangle_distances(a.points(), b.triangles(), short_out);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("out.distance"));
  }
  BatchResults with;
  with.resize(8, true);
  BatchOutput partial = with.view();
  partial.a_y = {};  // witnesses are all or nothing
  EXPECT_THROW(point_triangle_distances(a.points(), b.triangles(), partial), std::invalid_argument);
  // Unsupported instruction sets are refused.
  for (BatchIsa isa : {BatchIsa::kAvx2, BatchIsa::kAvx512}) {
    if (!batch_isa_supported(isa)) {
      EXPECT_THROW(point_triangle_distances(a.points(), b.triangles(), out.view(), isa),
                   std::invalid_argument);
    }
  }
}

TEST(DistanceBatch, SsvArraysHoldTriangles) {
  const std::vector<Ssv> tris = {
      Ssv::triangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0.1),
      Ssv::triangle({1, 2, 3}, {4, 5, 6}, {7, 8, 10}, 0.25),
      Ssv::point({0, 0, 0}, 0.1),
  };
  SsvArrays arrays;
  try {
    arrays.assign(SsvType::kTriangle, tris);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("expected triangle-SSVs, got a point-SSV at index 2"));
  }
  try {
    arrays.assign(SsvType::kLine, std::span(tris).first(2));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("got a triangle-SSV at index 0"));
  }
  arrays.assign(SsvType::kTriangle, std::span(tris).first(2));
  EXPECT_EQ(arrays.size(), 2u);
  EXPECT_EQ(arrays.type(), SsvType::kTriangle);
  const TriangleBatch t = arrays.triangles();
  EXPECT_EQ(t.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const std::span<const double> cols[9] = {t.x0, t.y0, t.z0, t.x1, t.y1, t.z1, t.x2, t.y2, t.z2};
    for (int k = 0; k < 9; ++k) EXPECT_EQ(cols[k][i], tris[i].vertex(k / 3)[k % 3]);
    EXPECT_EQ(t.r[i], tris[i].radius());
  }
  try {
    (void)arrays.points();
    FAIL() << "expected std::logic_error";
  } catch (const std::logic_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("SsvArrays::points: holds triangle-SSVs"));
  }
  EXPECT_THROW(arrays.lines(), std::logic_error);
  // Reused for points, the same object refuses the triangle view.
  arrays.assign(SsvType::kPoint, std::span(tris).subspan(2));
  try {
    (void)arrays.triangles();
    FAIL() << "expected std::logic_error";
  } catch (const std::logic_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("SsvArrays::triangles: holds point-SSVs"));
  }
}

TEST(DistanceBatch, SsvArraysRejectWrongTypes) {
  const std::vector<Ssv> mixed = {Ssv::point({0, 0, 0}, 0.1), Ssv::line({0, 0, 0}, {1, 0, 0}, 0.1)};
  SsvArrays arrays;
  try {
    arrays.assign(SsvType::kPoint, mixed);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("got a line-SSV at index 1"));
  }
  EXPECT_THROW(arrays.assign(SsvType::kTriangle, mixed), std::invalid_argument);
  arrays.assign(SsvType::kPoint, std::span(mixed).first(1));
  EXPECT_EQ(arrays.size(), 1u);
  EXPECT_EQ(arrays.points().r[0], 0.1);
  EXPECT_THROW(arrays.lines(), std::logic_error);
}

// The columns start on cache lines, an odd number of lines apart (so that no two of one array
// share an L1 set at the same index), and hold the values assigned.
TEST(DistanceBatch, ColumnsAreCacheLineAlignedAndAnOddNumberOfLinesApart) {
  auto address = [](const double* p) { return reinterpret_cast<std::uintptr_t>(p); };
  for (std::size_t n : {0u, 1u, 7u, 8u, 9u, 100u, 512u, 1000u, 1024u}) {
    SCOPED_TRACE(n);
    const std::size_t stride = batch_column_stride(n);
    EXPECT_GE(stride, n);
    EXPECT_LT(stride, n + 17);
    EXPECT_EQ(stride % 8, 0u);
    EXPECT_EQ(stride / 8 % 2, 1u);
    const Batch in = make_batch(SsvType::kLine, SsvType::kLine, static_cast<int>(n), 3u);
    SsvArrays lines;
    lines.assign(SsvType::kLine, std::span(in.a).first(n));
    const LineBatch l = lines.lines();
    const std::span<const double> cols[] = {l.x0, l.y0, l.z0, l.x1, l.y1, l.z1, l.r};
    for (int k = 0; k < 7; ++k) {
      EXPECT_EQ(cols[k].size(), n);
      EXPECT_EQ(address(cols[k].data()) % 64, 0u);
      EXPECT_EQ(cols[k].data() - cols[0].data(), static_cast<std::ptrdiff_t>(k * stride));
    }
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_EQ(l.x0[i], in.a[i].vertex(0).x());
      ASSERT_EQ(l.z1[i], in.a[i].vertex(1).z());
      ASSERT_EQ(l.r[i], in.a[i].radius());
    }
    const Batch tri = make_batch(SsvType::kPoint, SsvType::kTriangle, static_cast<int>(n), 3u);
    SsvArrays triangles;
    triangles.assign(SsvType::kTriangle, std::span(tri.b).first(n));
    const TriangleBatch t = triangles.triangles();
    const std::span<const double> tcols[] = {t.x0, t.y0, t.z0, t.x1, t.y1,
                                             t.z1, t.r,  t.x2, t.y2, t.z2};
    for (int k = 0; k < 10; ++k) {
      EXPECT_EQ(tcols[k].size(), n);
      EXPECT_EQ(address(tcols[k].data()) % 64, 0u);
      EXPECT_EQ(tcols[k].data() - tcols[0].data(), static_cast<std::ptrdiff_t>(k * stride));
    }
    BatchResults results;
    results.resize(n, true);
    const BatchOutput out = results.view();
    const std::span<double> outs[] = {out.distance, out.n_x, out.n_y, out.n_z, out.a_x,
                                      out.a_y,      out.a_z, out.b_x, out.b_y, out.b_z};
    for (int k = 0; k < 10; ++k) {
      EXPECT_EQ(outs[k].size(), n);
      EXPECT_EQ(address(outs[k].data()) % 64, 0u);
      EXPECT_EQ(outs[k].data() - outs[0].data(), static_cast<std::ptrdiff_t>(k * stride));
    }
  }
}

}  // namespace
}  // namespace hurdle::geometry
