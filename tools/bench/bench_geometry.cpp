// Geometry benchmarks: every SSV pair type, FCL's dedicated sphere/capsule routines on the same
// inputs, and the whole collision environment of a Lola-sized model. Prints the per-pair figures
// against TUM's published costs and the ratios to FCL after the Google Benchmark table.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/detail/primitive_shape_algorithm/capsule_capsule.h>
#include <fcl/narrowphase/detail/primitive_shape_algorithm/sphere_capsule.h>
#include <fcl/narrowphase/detail/primitive_shape_algorithm/sphere_sphere.h>
#include <fcl/narrowphase/detail/primitive_shape_algorithm/triangle_distance.h>

#include "geometry/collision_environment.hpp"
#include "geometry/distance.hpp"
#include "geometry/distance_batch.hpp"
#include "tools/bench/summary_reporter.hpp"

namespace {

using Eigen::Vector3d;
using hurdle::geometry::BatchIsa;
using hurdle::geometry::BatchResults;
using hurdle::geometry::CollisionEnvironment;
using hurdle::geometry::CollisionResult;
using hurdle::geometry::Ssv;
using hurdle::geometry::SsvArrays;
using hurdle::geometry::SsvType;

constexpr std::size_t kInputs = 1024;  // a power of two: index by mask

// Robot-scale random SSVs: centres within 1 m, cores 5 cm to 50 cm, radii 1 cm to 10 cm.
struct Inputs {
  std::vector<Ssv> a, b;
};

Ssv random_ssv(std::mt19937& rng, SsvType type) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> size(0.05, 0.5), radius(0.01, 0.1);
  const Vector3d c(u(rng), u(rng), u(rng));
  const double s = size(rng);
  auto vertex = [&] { return Vector3d(c + 0.5 * s * Vector3d(u(rng), u(rng), u(rng))); };
  const double r = radius(rng);
  if (type == SsvType::kPoint) return Ssv::point(vertex(), r);
  if (type == SsvType::kLine) return Ssv::line(vertex(), vertex(), r);
  return Ssv::triangle(vertex(), vertex(), vertex(), r);
}

const Inputs& inputs(SsvType ta, SsvType tb) {
  static std::map<int, Inputs> cache;
  const int key = static_cast<int>(ta) * 3 + static_cast<int>(tb);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  std::mt19937 rng(4242u + static_cast<unsigned>(key));
  Inputs in;
  for (std::size_t i = 0; i < kInputs; ++i) {
    in.a.push_back(random_ssv(rng, ta));
    in.b.push_back(random_ssv(rng, tb));
  }
  return cache.emplace(key, std::move(in)).first->second;
}

// The consumer of each result: every output goes into one of two running sums (one for the
// scalars, one for the vectors), so nothing is optimised away, and neither a store per pair nor
// a long chain of additions (Eigen's horizontal sums) is part of the figure. Two accumulators fit
// in registers; one per output would not (16 SSE registers).
struct Sums {
  double scalars = 0.0;
  Vector3d vectors = Vector3d::Zero();
  void add(const hurdle::geometry::SsvDistance& d) {
    scalars += d.distance + d.core_distance;
    vectors += ((d.p_core_A + d.p_core_B) + (d.p_surface_A + d.p_surface_B)) + d.n_BA;
  }
  // FCL's outputs: the distance and its two witness points.
  void add(double d, const Vector3d& p1, const Vector3d& p2) {
    scalars += d;
    vectors += p1 + p2;
  }
  void keep() {
    benchmark::DoNotOptimize(scalars);
    benchmark::DoNotOptimize(vectors);
  }
};

// One iteration runs the whole fixed set of kInputs pairs; the reported time is per pair. Every
// output of every result (all of SsvDistance) goes into the sums.
void run_pairs(benchmark::State& state, SsvType ta, SsvType tb) {
  const Inputs& in = inputs(ta, tb);
  for (auto _ : state) {
    Sums sums;
    for (std::size_t i = 0; i < kInputs; ++i)
      sums.add(hurdle::geometry::distance(in.a[i], in.b[i]));
    sums.keep();
  }
  state.counters["pairs"] = static_cast<double>(kInputs);
}

void point_point(benchmark::State& s) { run_pairs(s, SsvType::kPoint, SsvType::kPoint); }
void point_line(benchmark::State& s) { run_pairs(s, SsvType::kPoint, SsvType::kLine); }
void point_triangle(benchmark::State& s) { run_pairs(s, SsvType::kPoint, SsvType::kTriangle); }
void line_line(benchmark::State& s) { run_pairs(s, SsvType::kLine, SsvType::kLine); }
void line_triangle(benchmark::State& s) { run_pairs(s, SsvType::kLine, SsvType::kTriangle); }
void triangle_triangle(benchmark::State& s) {
  run_pairs(s, SsvType::kTriangle, SsvType::kTriangle);
}
BENCHMARK(point_point);
BENCHMARK(point_line);
BENCHMARK(point_triangle);
BENCHMARK(line_line);
BENCHMARK(line_triangle);
BENCHMARK(triangle_triangle);

// The batched kernels on the same inputs. The SoA copies are made beforehand (as FCL's shapes
// are); one call per iteration computes all kInputs pairs and writes every signed distance,
// direction and both core witnesses to memory (ten doubles per pair). `copy`: the iteration
// also fills the SoA arrays from the Ssv objects (what a caller holding Ssvs pays).
void run_batch(benchmark::State& state, SsvType ta, SsvType tb, BatchIsa isa, bool copy = false) {
  if (!hurdle::geometry::batch_isa_supported(isa)) {
    state.SkipWithError("instruction set not supported on this CPU");
    return;
  }
  const Inputs& in = inputs(ta, tb);
  SsvArrays a, b;
  a.assign(ta, in.a);
  b.assign(tb, in.b);
  BatchResults out;
  out.resize(kInputs, true);
  for (auto _ : state) {
    if (copy) {
      a.assign(ta, in.a);
      b.assign(tb, in.b);
    }
    if (ta == SsvType::kPoint && tb == SsvType::kPoint) {
      point_point_distances(a.points(), b.points(), out.view(), isa);
    } else if (ta == SsvType::kPoint && tb == SsvType::kTriangle) {
      point_triangle_distances(a.points(), b.triangles(), out.view(), isa);
    } else if (ta == SsvType::kPoint) {
      point_line_distances(a.points(), b.lines(), out.view(), isa);
    } else {
      line_line_distances(a.lines(), b.lines(), out.view(), isa);
    }
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(kInputs));
  state.SetLabel(to_string(isa));
  state.counters["pairs"] = static_cast<double>(kInputs);
}

const BatchIsa kBest = hurdle::geometry::batch_isa();
void point_point_batch(benchmark::State& s) {
  run_batch(s, SsvType::kPoint, SsvType::kPoint, kBest);
}
void point_line_batch(benchmark::State& s) { run_batch(s, SsvType::kPoint, SsvType::kLine, kBest); }
void line_line_batch(benchmark::State& s) { run_batch(s, SsvType::kLine, SsvType::kLine, kBest); }
void point_triangle_batch(benchmark::State& s) {
  run_batch(s, SsvType::kPoint, SsvType::kTriangle, kBest);
}
void line_line_batch_with_copy(benchmark::State& s) {
  run_batch(s, SsvType::kLine, SsvType::kLine, kBest, true);
}
void point_point_batch_avx2(benchmark::State& s) {
  run_batch(s, SsvType::kPoint, SsvType::kPoint, BatchIsa::kAvx2);
}
void point_line_batch_avx2(benchmark::State& s) {
  run_batch(s, SsvType::kPoint, SsvType::kLine, BatchIsa::kAvx2);
}
void line_line_batch_avx2(benchmark::State& s) {
  run_batch(s, SsvType::kLine, SsvType::kLine, BatchIsa::kAvx2);
}
void point_triangle_batch_avx2(benchmark::State& s) {
  run_batch(s, SsvType::kPoint, SsvType::kTriangle, BatchIsa::kAvx2);
}
void point_point_batch_baseline(benchmark::State& s) {
  run_batch(s, SsvType::kPoint, SsvType::kPoint, BatchIsa::kBaseline);
}
void point_line_batch_baseline(benchmark::State& s) {
  run_batch(s, SsvType::kPoint, SsvType::kLine, BatchIsa::kBaseline);
}
void line_line_batch_baseline(benchmark::State& s) {
  run_batch(s, SsvType::kLine, SsvType::kLine, BatchIsa::kBaseline);
}
void point_triangle_batch_baseline(benchmark::State& s) {
  run_batch(s, SsvType::kPoint, SsvType::kTriangle, BatchIsa::kBaseline);
}
BENCHMARK(point_point_batch);
BENCHMARK(point_line_batch);
BENCHMARK(line_line_batch);
BENCHMARK(point_triangle_batch);
BENCHMARK(line_line_batch_with_copy);
BENCHMARK(point_point_batch_avx2);
BENCHMARK(point_line_batch_avx2);
BENCHMARK(line_line_batch_avx2);
BENCHMARK(point_triangle_batch_avx2);
BENCHMARK(point_point_batch_baseline);
BENCHMARK(point_line_batch_baseline);
BENCHMARK(line_line_batch_baseline);
BENCHMARK(point_triangle_batch_baseline);

// FCL on the same inputs: spheres at the points, capsules around the segments (FCL's capsule is
// centred on its frame's origin along its z axis). Shapes and transforms are built beforehand.
struct FclShapes {
  std::vector<fcl::Sphered> spheres;
  std::vector<fcl::Capsuled> capsules;
  std::vector<fcl::Transform3d> poses;
};

FclShapes to_fcl(const std::vector<Ssv>& ssvs) {
  FclShapes out;
  for (const Ssv& s : ssvs) {
    fcl::Transform3d X = fcl::Transform3d::Identity();
    if (s.type() == SsvType::kPoint) {
      out.spheres.emplace_back(s.radius());
      X.translation() = s.vertex(0);
    } else {
      const Vector3d d = s.vertex(1) - s.vertex(0);
      out.capsules.emplace_back(s.radius(), d.norm());
      X.linear() = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), d).toRotationMatrix();
      X.translation() = 0.5 * (s.vertex(0) + s.vertex(1));
    }
    out.poses.push_back(X);
  }
  return out;
}

// Same harness as run_pairs: the whole set per iteration, every output consumed.
template <typename Call>
void run_fcl(benchmark::State& state, SsvType ta, SsvType tb, Call call) {
  const Inputs& in = inputs(ta, tb);
  const FclShapes a = to_fcl(in.a), b = to_fcl(in.b);
  for (auto _ : state) {
    Sums sums;
    for (std::size_t i = 0; i < kInputs; ++i) {
      double dist = 0.0;
      Vector3d p1, p2;
      call(a, b, i, &dist, &p1, &p2);
      sums.add(dist, p1, p2);
    }
    sums.keep();
  }
  state.counters["pairs"] = static_cast<double>(kInputs);
}

void fcl_sphere_sphere(benchmark::State& state) {
  run_fcl(state, SsvType::kPoint, SsvType::kPoint,
          [](const FclShapes& a, const FclShapes& b, std::size_t i, double* d, Vector3d* p1,
             Vector3d* p2) {
            fcl::detail::sphereSphereDistance(a.spheres[i], a.poses[i], b.spheres[i], b.poses[i], d,
                                              p1, p2);
          });
}

void fcl_sphere_capsule(benchmark::State& state) {
  run_fcl(state, SsvType::kPoint, SsvType::kLine,
          [](const FclShapes& a, const FclShapes& b, std::size_t i, double* d, Vector3d* p1,
             Vector3d* p2) {
            fcl::detail::sphereCapsuleDistance(a.spheres[i], a.poses[i], b.capsules[i], b.poses[i],
                                               d, p1, p2);
          });
}

void fcl_capsule_capsule(benchmark::State& state) {
  run_fcl(state, SsvType::kLine, SsvType::kLine,
          [](const FclShapes& a, const FclShapes& b, std::size_t i, double* d, Vector3d* p1,
             Vector3d* p2) {
            fcl::detail::capsuleCapsuleDistance(a.capsules[i], a.poses[i], b.capsules[i],
                                                b.poses[i], d, p1, p2);
          });
}
// FCL's triangle-triangle distance (PQP's TriDist): core distance and witnesses only.
void fcl_triangle_triangle(benchmark::State& state) {
  const Inputs& in = inputs(SsvType::kTriangle, SsvType::kTriangle);
  for (auto _ : state) {
    Sums sums;
    for (std::size_t i = 0; i < kInputs; ++i) {
      const Vector3d t1[3] = {in.a[i].vertex(0), in.a[i].vertex(1), in.a[i].vertex(2)};
      const Vector3d t2[3] = {in.b[i].vertex(0), in.b[i].vertex(1), in.b[i].vertex(2)};
      Vector3d p, q;
      const double d = fcl::detail::TriangleDistance<double>::triDistance(t1, t2, p, q);
      sums.add(d, p, q);
    }
    sums.keep();
  }
  state.counters["pairs"] = static_cast<double>(kInputs);
}
BENCHMARK(fcl_triangle_triangle);
BENCHMARK(fcl_sphere_sphere);
BENCHMARK(fcl_sphere_capsule);
BENCHMARK(fcl_capsule_capsule);

// A Lola-sized collision model: 17 segments, 30 SSVs, 100 self-collision pairs, 10 obstacles
// (two near the feet, eight farther ahead), standing pose with per-variant perturbations.
struct LolaLike {
  CollisionEnvironment env;
  std::vector<std::vector<Eigen::Isometry3d>> poses;  // variants
};

LolaLike make_lola_like(bool culling) {
  CollisionEnvironment::Options options;
  options.culling = culling;
  LolaLike m{CollisionEnvironment(options), {}};
  struct Seg {
    const char* name;
    std::vector<Ssv> ssvs;
    Vector3d p_W;
    int parent;
  };
  auto L = [](Vector3d a, Vector3d b, double r) { return Ssv::line(a, b, r); };
  auto P = [](Vector3d a, double r) { return Ssv::point(a, r); };
  auto T = [](Vector3d a, Vector3d b, Vector3d c, double r) { return Ssv::triangle(a, b, c, r); };
  std::vector<Seg> segs;
  for (int side = 0; side < 2; ++side) {
    const double y = side == 0 ? 0.09 : -0.09;
    const int base = static_cast<int>(segs.size());
    segs.push_back({"foot",
                    {L({-0.08, 0.03, 0.03}, {0.12, 0.03, 0.03}, 0.03),
                     L({-0.08, -0.03, 0.03}, {0.12, -0.03, 0.03}, 0.03)},
                    {0, y, 0},
                    base + 2});
    segs.push_back({"toe", {L({0, 0.03, 0.02}, {0, -0.03, 0.02}, 0.025)}, {0.16, y, 0}, base});
    segs.push_back({"shank",
                    {L({0, 0, 0.1}, {0, 0, 0.4}, 0.055), P({0, 0, 0.45}, 0.06)},
                    {0, y, 0.0},
                    base + 3});
    segs.push_back(
        {"thigh", {L({0, 0, 0.0}, {0, 0, 0.36}, 0.07), P({0.03, 0, 0.2}, 0.08)}, {0, y, 0.5}, 8});
  }
  segs.push_back(
      {"pelvis", {L({0, 0.1, 0}, {0, -0.1, 0}, 0.1), P({-0.05, 0, 0.05}, 0.1)}, {0, 0, 0.92}, 9});
  segs.push_back({"torso",
                  {T({0, 0.15, 0.1}, {0, -0.15, 0.1}, {0, 0, 0.5}, 0.12),
                   L({-0.05, 0.12, 0.45}, {-0.05, -0.12, 0.45}, 0.08)},
                  {0, 0, 1.0},
                  -1});
  for (int side = 0; side < 2; ++side) {
    const double y = side == 0 ? 0.24 : -0.24;
    const int base = static_cast<int>(segs.size());
    segs.push_back({"upper_arm",
                    {L({0, 0, 0}, {0, 0, -0.28}, 0.05), P({0, 0, -0.28}, 0.055)},
                    {0, y, 1.45},
                    9});
    segs.push_back({"lower_arm",
                    {L({0, 0, 0}, {0.05, 0, -0.26}, 0.045), P({0.05, 0, -0.26}, 0.04)},
                    {0, y, 1.17},
                    base});
    segs.push_back({"hand", {P({0, 0, 0}, 0.05)}, {0.06, y, 0.88}, base + 1});
  }
  segs.push_back({"head",
                  {P({0, 0, 0.12}, 0.12), L({0.08, 0.05, 0.1}, {0.08, -0.05, 0.1}, 0.04)},
                  {0, 0, 1.55},
                  9});
  for (const auto& s : segs) m.env.add_segment(s.name, s.ssvs);
  const int n = static_cast<int>(segs.size());
  int pairs = 0;
  for (int i = 0; i < n && pairs < 100; ++i) {
    for (int j = i + 1; j < n && pairs < 100; ++j) {
      if (segs[static_cast<std::size_t>(i)].parent == j ||
          segs[static_cast<std::size_t>(j)].parent == i)
        continue;
      m.env.add_self_pair(i, j);
      ++pairs;
    }
  }
  // Obstacles: two within reach of the feet, eight ahead at 1-3 m.
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 10; ++k) {
    const Vector3d c = k < 2 ? Vector3d(0.3, k == 0 ? 0.1 : -0.2, 0.08)
                             : Vector3d(1.0 + k * 0.25, u(rng), 0.1 + 0.1 * std::abs(u(rng)));
    std::vector<Ssv> o;
    if (k % 3 == 0) o.push_back(L(c + Vector3d(0, -0.15, 0), c + Vector3d(0, 0.15, 0), 0.08));
    if (k % 3 == 1)
      o.push_back(T(c + Vector3d(0, -0.06, -0.05), c + Vector3d(0, 0.06, -0.05),
                    c + Vector3d(0, 0, 0.2), 0.04));
    if (k % 3 == 2) {
      o.push_back(P(c, 0.1));
      o.push_back(L(c, c + Vector3d(0.2, 0.1, 0), 0.05));
    }
    m.env.add_obstacle(static_cast<hurdle::geometry::ObstacleId>(k + 1), o);
  }
  for (int v = 0; v < 16; ++v) {
    std::vector<Eigen::Isometry3d> X;
    for (const auto& s : segs) {
      Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
      x.linear() = Eigen::AngleAxisd(0.15 * u(rng), Vector3d(u(rng), u(rng), u(rng)).normalized())
                       .toRotationMatrix();
      x.translation() =
          s.p_W + Vector3d(0.2 * v / 16.0, 0, 0) + 0.01 * Vector3d(u(rng), u(rng), u(rng));
      X.push_back(x);
    }
    m.poses.push_back(std::move(X));
  }
  return m;
}

void run_environment(benchmark::State& state, bool culling) {
  const LolaLike m = make_lola_like(culling);
  CollisionResult result;
  m.env.evaluate(m.poses[0], result);  // sizes the workspace
  std::size_t v = 0;
  for (auto _ : state) {
    m.env.evaluate(m.poses[v], result);
    benchmark::DoNotOptimize(result.self_pairs.data());
    v = (v + 1) & 15;
  }
  int ssvs = 0;
  for (int s = 0; s < m.env.segment_count(); ++s)
    ssvs += static_cast<int>(m.env.segment_ssvs(s).size());
  state.counters["segments"] = m.env.segment_count();
  state.counters["robot_ssvs"] = ssvs;
  state.counters["self_pairs"] = m.env.self_pair_count();
  state.counters["obstacles"] = m.env.obstacle_count();
  state.counters["ssv_pairs"] = result.ssv_pairs_evaluated;
}

void environment_culled(benchmark::State& s) { run_environment(s, true); }
void environment_all_pairs(benchmark::State& s) { run_environment(s, false); }
BENCHMARK(environment_culled)->Unit(benchmark::kMicrosecond);
BENCHMARK(environment_all_pairs)->Unit(benchmark::kMicrosecond);

void print_summary(const hurdle::bench::SummaryReporter& reporter) {
  auto get = [&](const std::string& name) { return reporter.ns(name); };
  std::printf("\nPer pair [ns], hurdle vs. TUM's published SSV costs (broccoli, 2021):\n");
  const std::pair<const char*, double> targets[] = {
      {"point_point", 2.3}, {"point_line", 4.4},     {"point_triangle", 13.4},
      {"line_line", 17.0},  {"line_triangle", 42.0}, {"triangle_triangle", 80.0}};
  for (const auto& [name, target] : targets) {
    const double t = get(name);
    if (t < 0) continue;
    std::printf("  %-18s %7.2f ns   target <= %5.1f%s   %s\n", name, t, target,
                std::string(name) == "triangle_triangle" ? " (TUM 261)" : "          ",
                t <= target ? "met" : "MISSED");
  }
  std::printf("\nhurdle vs. FCL 0.7 dedicated routines, same inputs (FCL time / hurdle time):\n");
  const std::pair<const char*, const char*> peers[] = {
      {"point_point", "fcl_sphere_sphere"},
      {"point_line", "fcl_sphere_capsule"},
      {"line_line", "fcl_capsule_capsule"},
      {"triangle_triangle", "fcl_triangle_triangle"}};
  for (const auto& [ours, theirs] : peers) {
    const double a = get(ours), b = get(theirs);
    if (a <= 0 || b <= 0) continue;
    std::printf("  %-18s %7.2f ns   %-20s %7.2f ns   ratio %5.2fx%s\n", ours, a, theirs, b, b / a,
                std::string(ours) == "line_line"
                    ? (b / a >= 3.0 ? "  (target >= 3x: met)" : "  (target >= 3x: MISSED)")
                    : "");
  }
  std::printf(
      "\nBatched kernels (%s unless named; SoA in, distance, n_BA and both core witnesses"
      " out) [ns per pair]:\n",
      to_string(kBest));
  const std::tuple<const char*, const char*, double> batches[] = {
      {"point_point_batch", "point_point", 2.3},
      {"point_line_batch", "point_line", 4.4},
      {"line_line_batch", "line_line", 17.0},
      {"line_line_batch_with_copy", "line_line", 17.0},
      {"point_triangle_batch", "point_triangle", 13.4},
      {"point_point_batch_avx2", "point_point", 2.3},
      {"point_line_batch_avx2", "point_line", 4.4},
      {"line_line_batch_avx2", "line_line", 17.0},
      {"point_triangle_batch_avx2", "point_triangle", 13.4},
      {"point_point_batch_baseline", "point_point", 2.3},
      {"point_line_batch_baseline", "point_line", 4.4},
      {"line_line_batch_baseline", "line_line", 17.0},
      {"point_triangle_batch_baseline", "point_triangle", 13.4}};
  for (const auto& [name, scalar, target] : batches) {
    const double t = get(name), s = get(scalar);
    if (t <= 0) continue;
    std::printf("  %-26s %7.2f ns   target <= %5.1f   %-6s   scalar %s %.2f ns, speed-up %.1fx\n",
                name, t, target, t <= target ? "met" : "MISSED", scalar, s, s / t);
  }
  std::printf("\nBatched vs. FCL 0.7 dedicated routines, same inputs (FCL time / batch time):\n");
  const std::pair<const char*, const char*> batch_peers[] = {
      {"point_point_batch", "fcl_sphere_sphere"},
      {"point_line_batch", "fcl_sphere_capsule"},
      {"line_line_batch", "fcl_capsule_capsule"},
      {"line_line_batch_with_copy", "fcl_capsule_capsule"},
      {"line_line_batch_avx2", "fcl_capsule_capsule"},
      {"line_line_batch_baseline", "fcl_capsule_capsule"}};
  for (const auto& [ours, theirs] : batch_peers) {
    const double a = get(ours), b = get(theirs);
    if (a <= 0 || b <= 0) continue;
    const bool capsules = std::string(theirs) == "fcl_capsule_capsule";
    std::printf(
        "  %-26s %7.2f ns   %-20s %7.2f ns   ratio %5.2fx%s\n", ours, a, theirs, b, b / a,
        capsules ? (b / a >= 3.0 ? "  (target >= 3x: met)" : "  (target >= 3x: MISSED)") : "");
  }
  const double culled = get("environment_culled"), all = get("environment_all_pairs");
  if (culled > 0) {
    std::printf("\nLola-sized environment: %.2f us with culling (target < 10 us: %s)", culled / 1e3,
                culled < 1e4 ? "met" : "MISSED");
    if (all > 0)
      std::printf(", %.2f us all pairs, culling speed-up %.1fx", all / 1e3, all / culled);
    std::printf("\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  hurdle::bench::SummaryReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  print_summary(reporter);
  benchmark::Shutdown();
  return 0;
}
