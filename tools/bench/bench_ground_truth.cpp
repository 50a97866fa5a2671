// The exact ground-truth clearance check of one control cycle (pipeline/ground_truth.hpp): Lola's
// true link geometry (15 segments, 17 boxes and cylinders) posed by forward kinematics, against
// ten true obstacle meshes near the swing foot (exp1-like boxes, prisms and cylinders built from
// datasets' shapes) and the floor. Peer in the same binary: the brute-force query (every
// triangle of every obstacle, no BVH, no pruning).

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "datasets/ground_truth.hpp"
#include "pipeline/ground_truth.hpp"
#include "summary_reporter.hpp"
#include "walking/walk.hpp"

namespace hurdle {
namespace {

using Eigen::Vector3d;

struct Setup {
  walking::RobotModel model =
      walking::RobotModel::from_urdf_file(walking::default_model_dir() + "/lola.urdf");
  walking::CollisionModel collision = walking::CollisionModel::from_json_file(
      walking::default_model_dir() + "/lola_collision.json", model);
  std::vector<walking::RobotState> states;  // the first right swing of a walk, every 2 ms
  std::vector<double> times;
  datasets::Scene scene;
  int triangles = 0;

  Setup() {
    walking::WalkOptions options;
    walking::set_three_mass_model(model, options.pattern);
    walking::StepPlanner planner(options.limits);
    const std::vector<walking::Footstep> steps = planner.plan(
        std::vector<walking::WalkCommand>{walking::WalkCommand::walk_steps(1.0, 0.25)});
    walking::WalkingPatternGenerator generator(options.pattern);
    generator.reset({0.0, 0.5 * options.limits.nominal_step_width, 0.0},
                    {0.0, -0.5 * options.limits.nominal_step_width, 0.0},
                    static_cast<int>(steps.size()));
    for (const walking::Footstep& s : steps) generator.add_footstep(s);
    generator.finish();
    while (!generator.done()) generator.plan_step();
    walking::RobotState initial;
    initial.q = walking::nominal_posture(model);
    walking::RmrcController controller(model, collision, walking::ControllerOptions{}, initial,
                                       initial.q);
    const auto& samples = generator.samples();
    controller.settle(walking::to_task_reference(samples.front()));
    int swing = -1;
    for (const walking::TaskSample& s : samples) {
      controller.step(walking::to_task_reference(s));
      if (!s.double_support && swing < 0) swing = s.step;
      if (!s.double_support && s.step == swing) {
        states.push_back(controller.state());
        times.push_back(s.t);
      }
      if (swing >= 0 && s.step > swing) break;
    }
    // Ten obstacles beside, ahead of and behind the swing foot's path and beside the stance
    // foot, 4-17 cm from the feet (sizes 0.6-0.7 of exp1's box and exp2's prism, 3 cm
    // cylinders), relative to the swing foot at mid-swing; +dy points away from the stance foot.
    walking::KinematicsData kin(model);
    walking::forward_kinematics(model, states[states.size() / 2], kin);
    const walking::Side side = steps[static_cast<std::size_t>(swing)].swing;
    const Vector3d foot = kin.X_WB[static_cast<std::size_t>(model.body_index(
                                       side == walking::Side::kRight ? "right_foot" : "left_foot"))]
                              .translation();
    const double away = side == walking::Side::kRight ? -1.0 : 1.0;
    const datasets::ShapeKind kinds[3] = {datasets::ShapeKind::kBox, datasets::ShapeKind::kPrism,
                                          datasets::ShapeKind::kCylinder};
    const Vector3d sizes[3] = {{0.048, 0.21, 0.097}, {0.063, 0.09, 0.21}, {0.03, 0.03, 0.2}};
    const double at[10][2] = {{-0.30, 0.22}, {-0.10, 0.20}, {0.10, 0.21},  {0.30, 0.22},
                              {0.50, 0.00},  {-0.52, 0.0},  {0.50, -0.25}, {-0.50, -0.28},
                              {0.00, -0.45}, {0.25, 0.40}};
    for (int i = 0; i < 10; ++i) {
      datasets::SceneObstacle o;
      o.id = i + 1;
      o.shape.kind = kinds[i % 3];
      o.shape.size = sizes[i % 3];
      o.shape.mesh_O = datasets::shape_mesh(o.shape.kind, o.shape.size);
      o.X_WO.linear() = Eigen::AngleAxisd(0.1 * (i % 3 - 1), Vector3d::UnitZ()).toRotationMatrix();
      o.X_WO.translation() = Vector3d(foot.x() + at[i][0], foot.y() + away * at[i][1], 0.0);
      scene.obstacles.push_back(o);
      triangles += static_cast<int>(o.shape.mesh_O.triangles.size());
    }
  }
};

const Setup& setup() {
  static const Setup s;
  return s;
}

enum class Mode { kLeast, kPerSolid, kBruteForce };

template <Mode kMode>
void check_cycle(benchmark::State& state, bool convex_hulls) {
  const Setup& s = setup();
  datasets::TrueClearance::Options options;
  options.convex_hulls = convex_hulls;
  const datasets::TrueClearance gt(s.scene, options);
  walking::KinematicsData kin(s.model);
  std::vector<geometry::ConvexSolid> solids;
  std::vector<int> segment_of;
  std::vector<datasets::SolidClearance> out;
  std::size_t k = 0;
  double least = 1e9, contacts = 0;
  for (auto _ : state) {
    solids.clear();
    segment_of.clear();
    pipeline::robot_solids(s.model, s.collision, s.states[k], kin, solids, &segment_of);
    if constexpr (kMode == Mode::kBruteForce) {
      out = gt.query_brute_force(solids, s.times[k]);
    } else if constexpr (kMode == Mode::kPerSolid) {
      gt.query(solids, s.times[k], out);
    } else {
      gt.query_least(solids, s.times[k], out);
    }
    for (const datasets::SolidClearance& c : out) {
      least = std::min(least, c.distance);
      contacts += c.intersecting;
    }
    benchmark::DoNotOptimize(out.data());
    if (++k == s.states.size()) k = 0;
  }
  state.counters["solids"] = static_cast<double>(solids.size());
  state.counters["triangles"] = s.triangles;
  state.counters["least_m"] = least;
  state.counters["contacts"] = benchmark::Counter(contacts, benchmark::Counter::kAvgIterations);
}

// What check_ground_truth runs per cycle: the least distance over the solids (query_least), the
// (convex) obstacles as polytopes, one GJK per near solid-obstacle pair.
void gt_clearance(benchmark::State& state) { check_cycle<Mode::kLeast>(state, true); }
// Every solid's own distance exact (query).
void gt_clearance_per_solid(benchmark::State& state) { check_cycle<Mode::kPerSolid>(state, true); }
// Every obstacle by Embree BVH candidates, one GJK per candidate triangle (query_least).
void gt_clearance_bvh(benchmark::State& state) { check_cycle<Mode::kLeast>(state, false); }
void gt_clearance_brute_force(benchmark::State& state) {
  check_cycle<Mode::kBruteForce>(state, true);
}
BENCHMARK(gt_clearance)->Unit(benchmark::kMicrosecond);
BENCHMARK(gt_clearance_per_solid)->Unit(benchmark::kMicrosecond);
BENCHMARK(gt_clearance_bvh)->Unit(benchmark::kMicrosecond);
BENCHMARK(gt_clearance_brute_force)->Unit(benchmark::kMicrosecond);

void print_summary(const bench::SummaryReporter& reporter) {
  const double fast = reporter.ns("gt_clearance"), brute = reporter.ns("gt_clearance_brute_force");
  const double bvh = reporter.ns("gt_clearance_bvh");
  const double per_solid = reporter.ns("gt_clearance_per_solid");
  std::printf(
      "\nGround-truth clearance, one cycle (17 true solids, 10 obstacles near the swing foot):\n");
  if (fast > 0) {
    std::printf("  least over the solids, polytopes + GJK          %8.2f us   target < 20 us: %s\n",
                fast / 1e3, fast < 2e4 ? "met" : "MISSED");
  }
  if (per_solid > 0) {
    std::printf("  every solid's distance, polytopes + GJK         %8.2f us", per_solid / 1e3);
    if (fast > 0) std::printf("   (%.1fx the least)", per_solid / fast);
    std::printf("\n");
  }
  if (bvh > 0) {
    std::printf("  least, BVH candidates (Embree) + GJK            %8.2f us   target < 20 us: %s",
                bvh / 1e3, bvh < 2e4 ? "met" : "MISSED");
    if (fast > 0) std::printf("   (%.1fx the polytopes)", bvh / fast);
    std::printf("\n");
  }
  if (brute > 0) {
    std::printf("  brute force (every solid, every triangle, GJK)  %8.2f us", brute / 1e3);
    if (fast > 0) std::printf("   (%.0fx the least)", brute / fast);
    if (per_solid > 0) std::printf("   (%.0fx every solid's)", brute / per_solid);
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
