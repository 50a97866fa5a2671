// The 2 ms control cycle of the simulated Lola (kinematics, Jacobians, weighted pseudoinverse,
// null-space term, self-collision distances), replaying a 10-step walk's reference, and its
// parts. Registered into hurdle_bench_walking (main in bench_walking.cpp).

#include <benchmark/benchmark.h>

#include <vector>

#include "walking/walk.hpp"

namespace hurdle::walking {
namespace {

struct Lola {
  RobotModel model = RobotModel::from_urdf_file(default_model_dir() + "/lola.urdf");
  CollisionModel collision =
      CollisionModel::from_json_file(default_model_dir() + "/lola_collision.json", model);
  std::vector<TaskReference> walk;  // the ideal reference of a 10-step walk, every 2 ms
  Lola() {
    WalkOptions options;
    set_three_mass_model(model, options.pattern);
    StepPlanner planner(options.limits);
    const std::vector<Footstep> steps =
        planner.plan(std::vector<WalkCommand>{WalkCommand::walk_steps(2.5, 0.25)});
    WalkingPatternGenerator generator(options.pattern);
    generator.reset({0.0, 0.5 * options.limits.nominal_step_width, 0.0},
                    {0.0, -0.5 * options.limits.nominal_step_width, 0.0},
                    static_cast<int>(steps.size()));
    for (const Footstep& s : steps) generator.add_footstep(s);
    generator.finish();
    while (!generator.done()) generator.plan_step();
    for (const TaskSample& s : generator.samples()) walk.push_back(to_task_reference(s));
  }
};

const Lola& lola() {
  static const Lola instance;
  return instance;
}

void control_cycle(benchmark::State& state) {
  const Lola& l = lola();
  RobotState initial;
  initial.q = nominal_posture(l.model);
  RmrcController controller(l.model, l.collision, ControllerOptions{}, initial, initial.q);
  controller.settle(l.walk.front());
  std::size_t k = 0;
  int active = 0;
  for (auto _ : state) {
    const CycleReport& r = controller.step(l.walk[k]);
    active += r.active_self_pairs;
    benchmark::DoNotOptimize(r.position_error);
    if (++k == l.walk.size()) {
      k = 0;
      state.PauseTiming();
      controller.settle(l.walk.front());
      state.ResumeTiming();
    }
  }
  state.counters["active_self_pairs"] =
      benchmark::Counter(active, benchmark::Counter::kAvgIterations);
}
BENCHMARK(control_cycle)->Unit(benchmark::kMicrosecond);

void forward_kinematics_only(benchmark::State& state) {
  const Lola& l = lola();
  KinematicsData data(l.model);
  RobotState s;
  s.q = nominal_posture(l.model);
  for (auto _ : state) {
    forward_kinematics(l.model, s, data);
    benchmark::DoNotOptimize(data.p_WCm);
  }
}
BENCHMARK(forward_kinematics_only)->Unit(benchmark::kMicrosecond);

void self_collision_only(benchmark::State& state) {
  const Lola& l = lola();
  KinematicsData data(l.model);
  RobotState s;
  s.q = nominal_posture(l.model);
  forward_kinematics(l.model, s, data);
  const geometry::CollisionEnvironment env = l.collision.make_environment({});
  std::vector<Eigen::Isometry3d> X_WS;
  for (const CollisionSegment& seg : l.collision.segments) X_WS.push_back(data.X_WB[seg.body]);
  geometry::CollisionResult result;
  for (auto _ : state) {
    env.evaluate(X_WS, result);
    benchmark::DoNotOptimize(result.pairs_evaluated);
  }
}
BENCHMARK(self_collision_only)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace hurdle::walking
