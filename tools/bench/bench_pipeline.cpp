// The closed loop of `hurdle run` (pipeline/closed_loop.hpp): the first 10 s of walking the
// course with the head camera at 30 Hz (Embree render, Kinect model, detector, tracker, SSTA
// re-plans, the 2 ms control cycle), as the real-time factor (target >= 10x real time on one
// core) and per-stage figures. Peers in the same run: the camera at 10 Hz, at 320x240, and the
// walk alone (OnlineWalk with the true obstacle models known from the start: no camera).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>

#include "datasets/scene.hpp"
#include "pipeline/closed_loop.hpp"
#include "pipeline/obstacle_models.hpp"
#include "summary_reporter.hpp"
#include "walking/online_walk.hpp"
#include "walking/walk.hpp"

namespace hurdle {
namespace {

constexpr double kSimulated = 10.0;  // [s] of walking

struct Setup {
  walking::RobotModel model =
      walking::RobotModel::from_urdf_file(walking::default_model_dir() + "/lola.urdf");
  walking::CollisionModel collision = walking::CollisionModel::from_json_file(
      walking::default_model_dir() + "/lola_collision.json", model);
  datasets::Scene course = datasets::builtin_scene("course");
};

const Setup& setup() {
  static const Setup s;
  return s;
}

// The last run's figures per benchmark, for the summary.
std::map<std::string, pipeline::ClosedLoopResult>& results() {
  static std::map<std::string, pipeline::ClosedLoopResult> r;
  return r;
}

void closed_loop(benchmark::State& state, const std::string& name, double rate_hz,
                 bool qvga = false) {
  const Setup& s = setup();
  pipeline::ClosedLoopOptions o;
  o.camera_rate_hz = rate_hz;
  if (qvga) o.use_kinect_qvga();
  o.max_time_s = kSimulated;
  pipeline::ClosedLoopResult r;
  for (auto _ : state) {
    r = pipeline::run_closed_loop(s.course, s.model, s.collision, o);
    benchmark::DoNotOptimize(r.sim_time_s);
  }
  state.counters["rtf"] = r.real_time_factor;
  state.counters["frames"] = r.frames;
  state.counters["render_ms"] = r.render.median_ms;
  state.counters["perceive_ms"] = r.perception.median_ms;
  state.counters["replan_max_ms"] = r.replan.max_ms;
  state.counters["cycle_us"] = 1e3 * r.control.median_ms;
  results()[name] = std::move(r);
}

void course_10s(benchmark::State& state) { closed_loop(state, "course_10s", 30.0); }
void course_10s_camera_10hz(benchmark::State& state) {
  closed_loop(state, "course_10s_camera_10hz", 10.0);
}

void course_10s_qvga(benchmark::State& state) { closed_loop(state, "course_10s_qvga", 30.0, true); }

void course_10s_walk_only(benchmark::State& state) {
  const Setup& s = setup();
  const std::vector<walking::Obstacle> obstacles =
      pipeline::obstacle_models(s.course, 0.0, pipeline::ObstacleModelKind::kEnclosing);
  const pipeline::ClosedLoopOptions o;
  double distance = 0.0;  // a metre past the farthest obstacle, as the closed loop walks
  for (const datasets::SceneObstacle& ob : s.course.obstacles) {
    for (const Eigen::Vector3d& v : ob.mesh_W(0.0).vertices) distance = std::max(distance, v.x());
  }
  distance += 1.0;
  for (auto _ : state) {
    walking::OnlineWalk walk(s.model, s.collision, distance, o.step_length, o.walk);
    walk.set_obstacles(obstacles);
    while (walk.time() < kSimulated && walk.step()) {
    }
    benchmark::DoNotOptimize(walk.time());
  }
}

BENCHMARK(course_10s)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();
BENCHMARK(course_10s_camera_10hz)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();
BENCHMARK(course_10s_qvga)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();
BENCHMARK(course_10s_walk_only)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

void print_stage(const char* name, const pipeline::StageTiming& t) {
  std::printf("  %-14s %8.3f ms median %8.3f ms worst  (%d, %.0f ms in all)\n", name, t.median_ms,
              t.max_ms, t.count, t.total_ms);
}

void print_summary(const bench::SummaryReporter& reporter) {
  const double loop = reporter.ns("course_10s"), slow = reporter.ns("course_10s_camera_10hz");
  const double walk = reporter.ns("course_10s_walk_only");
  const double qvga = reporter.ns("course_10s_qvga");
  std::printf("\nSummary (course, first %.0f s of walking):\n", kSimulated);
  if (loop > 0) {
    const double rtf = kSimulated / (loop * 1e-9);
    std::printf("  closed loop, camera 30 Hz: %.0f ms wall = %.2fx real time (target >= 10x: %s)\n",
                loop * 1e-6, rtf, rtf >= 10.0 ? "met" : "missed");
    const auto it = results().find("course_10s");
    if (it != results().end()) {
      const pipeline::ClosedLoopResult& r = it->second;
      print_stage("render", r.render);
      print_stage("perception", r.perception);
      print_stage("SSTA re-plan", r.replan);
      print_stage("control cycle", r.control);
      std::printf("  per simulated second: render %.0f ms, perception %.0f ms, control %.0f ms\n",
                  r.render.total_ms / kSimulated, r.perception.total_ms / kSimulated,
                  r.control.total_ms / kSimulated);
    }
  }
  if (slow > 0) {
    std::printf("  camera 10 Hz: %.2fx real time", kSimulated / (slow * 1e-9));
    if (loop > 0) std::printf(" (30 Hz costs %.2fx as much)", loop / slow);
    std::printf("\n");
  }
  if (qvga > 0) {
    std::printf("  camera 30 Hz at 320x240: %.2fx real time", kSimulated / (qvga * 1e-9));
    if (loop > 0) std::printf(" (640x480 costs %.2fx as much)", loop / qvga);
    std::printf("\n");
  }
  if (walk > 0) {
    std::printf("  walk alone (no camera): %.2fx real time", kSimulated / (walk * 1e-9));
    if (loop > 0) std::printf("; perception in the loop costs %.1fx the walk", loop / walk);
    std::printf("\n");
  }
}

}  // namespace
}  // namespace hurdle

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  hurdle::bench::SummaryReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  hurdle::print_summary(reporter);
  benchmark::Shutdown();
  return 0;
}
