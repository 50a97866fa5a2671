// Datasets benchmarks: Embree depth renders (VGA, 16-ray packets, robust scenes) of the paper's
// exp1 scene and of a 100k-triangle scene, with and without the sensor model, and ground-truth
// closest-point queries.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <random>

#include "datasets/embree_scene.hpp"
#include "datasets/scene.hpp"
#include "datasets/sensor_model.hpp"
#include "geometry/ssv.hpp"

namespace {

using hurdle::datasets::CameraPath;
using hurdle::datasets::EmbreeScene;
using hurdle::datasets::Intrinsics;
using hurdle::datasets::Scene;

// Two geodesic-sphere meshes ahead of the camera: 81,920 + 20,480 triangles (levels 6 and 5).
Scene dense_scene() {
  Scene s;
  s.name = "dense";
  int id = 1;
  for (const auto& [center, radius, deviation] :
       {std::tuple{Eigen::Vector3d(1.6, -0.3, 0.4), 0.4, 1e-4},
        std::tuple{Eigen::Vector3d(2.2, 0.5, 0.3), 0.3, 3e-4}}) {
    hurdle::datasets::SceneObstacle o;
    o.id = id++;
    o.shape.kind = hurdle::datasets::ShapeKind::kMesh;
    o.shape.mesh_O =
        hurdle::geometry::tessellate(hurdle::geometry::Ssv::point(center, radius), deviation).mesh;
    s.obstacles.push_back(std::move(o));
  }
  return s;
}

void render(benchmark::State& state, const Scene& scene) {
  const EmbreeScene es(scene);
  const Intrinsics K;
  const CameraPath path;
  int i = 0;
  for (auto _ : state) {
    auto d = es.render(K, path.pose_at(0.01 * (i++ % 100)));
    benchmark::DoNotOptimize(d.depth_m.data());
  }
  state.counters["triangles"] = es.triangle_count();
  state.counters["Mrays_per_s"] = benchmark::Counter(
      static_cast<double>(K.width * K.height) * static_cast<double>(state.iterations()) / 1e6,
      benchmark::Counter::kIsRate);
}

void render_exp1(benchmark::State& s) { render(s, hurdle::datasets::builtin_scene("exp1")); }
void render_dense(benchmark::State& s) { render(s, dense_scene()); }
BENCHMARK(render_exp1)->Unit(benchmark::kMillisecond);
BENCHMARK(render_dense)->Unit(benchmark::kMillisecond);

void render_exp1_kinect(benchmark::State& state) {
  const EmbreeScene es(hurdle::datasets::builtin_scene("exp1"));
  const Intrinsics K;
  const auto sensor = hurdle::datasets::SensorModel::kinect();
  std::mt19937 rng(1);
  std::vector<float> incidence;
  for (auto _ : state) {
    auto d = es.render(K, CameraPath{}.pose_at(0.5), nullptr, &incidence);
    sensor.apply(d, incidence, K, rng);
    benchmark::DoNotOptimize(d.depth_m.data());
  }
}
BENCHMARK(render_exp1_kinect)->Unit(benchmark::kMillisecond);

void point_queries(benchmark::State& state, const Scene& scene) {
  const EmbreeScene es(scene);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < 1024; ++i) p.emplace_back(1.8 + u(rng), 0.8 * u(rng), 0.5 + 0.5 * u(rng));
  std::size_t i = 0;
  for (auto _ : state) {
    auto c = es.closest_point(p[i]);
    benchmark::DoNotOptimize(c);
    i = (i + 1) & 1023;
  }
  state.counters["triangles"] = es.triangle_count();
  state.counters["queries_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
void point_query_exp1(benchmark::State& s) {
  point_queries(s, hurdle::datasets::builtin_scene("exp1"));
}
void point_query_dense(benchmark::State& s) { point_queries(s, dense_scene()); }
BENCHMARK(point_query_exp1)->Unit(benchmark::kMicrosecond);
BENCHMARK(point_query_dense)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
