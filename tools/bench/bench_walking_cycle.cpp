// The 2 ms control cycle of the simulated Lola (kinematics, Jacobians, weighted pseudoinverse,
// null-space term, self-collision distances), replaying a 10-step walk's reference, and its
// parts. Registered into hurdle_bench_walking (main in bench_walking.cpp).

#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <span>
#include <vector>

#include "walking/online_walk.hpp"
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

// One control cycle with RCA: the right foot swings among ten obstacles near it (line-SSVs
// around the foot, all inside the robot's bounding line and most within the activation
// distance), so every obstacle pair is evaluated and the gradient projected each cycle.
void rca_cycle_10_obstacles(benchmark::State& state) {
  const Lola& l = lola();
  RobotState initial;
  initial.q = nominal_posture(l.model);
  ControllerOptions options;
  options.rca.enabled = true;
  RmrcController controller(l.model, l.collision, options, initial, initial.q);
  const TaskReference still = l.walk.front();
  controller.settle(still);
  const Eigen::Vector3d foot = controller.achieved().X_WF[1].translation();
  for (int i = 0; i < 10; ++i) {
    const double a = 0.6 * i;
    const Eigen::Vector3d p =
        foot + Eigen::Vector3d(0.2 * std::cos(a), 0.2 * std::sin(a) - 0.05, 0.05);
    controller.add_obstacle(static_cast<geometry::ObstacleId>(i + 1),
                            {geometry::Ssv::line(p, p + Eigen::Vector3d(0, 0.05, 0), 0.04)});
  }
  const RobotState start = controller.state();
  const SwingContext swing{1, 0.3, 0.5};
  int active = 0, evaluated = 0, k = 0;
  for (auto _ : state) {
    const CycleReport& r = controller.step(still, swing);
    active += r.rca.active_pairs;
    evaluated += controller.self_collision().pairs_evaluated;
    benchmark::DoNotOptimize(r.position_error);
    if (++k == 200) {  // stay near the obstacles
      k = 0;
      state.PauseTiming();
      controller.set_state(start);
      controller.reset_rca();
      state.ResumeTiming();
    }
  }
  state.counters["active_obstacle_pairs"] =
      benchmark::Counter(active, benchmark::Counter::kAvgIterations);
  state.counters["pairs_evaluated"] =
      benchmark::Counter(evaluated, benchmark::Counter::kAvgIterations);
}
BENCHMARK(rca_cycle_10_obstacles)->Unit(benchmark::kMicrosecond);

// SSTA for a walk past the paper's exp1 obstacle: the decision, the footsteps and their checks.
void ssta_exp1(benchmark::State& state) {
  const Obstacle box{1, {geometry::Ssv::line({1.2, -0.392, 0.07}, {1.2, -0.042, 0.07}, 0.10)}};
  const StepLimits limits = lola_step_limits();
  std::size_t steps = 0;
  for (auto _ : state) {
    const SstaPlan plan = plan_ssta(0.0, 2.4, 0.3, std::span(&box, 1), limits);
    steps = plan.footsteps.size();
    benchmark::DoNotOptimize(plan.footsteps.data());
  }
  state.counters["footsteps"] = static_cast<double>(steps);
}
BENCHMARK(ssta_exp1)->Unit(benchmark::kMicrosecond);

// SSTA for one step and the pattern of that step's swing adapted (adapt_swing + the quintic).
void ssta_one_step(benchmark::State& state) {
  Vector6d from = Vector6d::Zero(), to = Vector6d::Zero();
  to(0) = 0.48;
  const SwingSupportPoints points = make_swing_points(from, to, 0.05, 1.2);
  SwingEdit e;
  e.mode = SwingMode::kOver;
  e.height = 0.2;
  e.x_begin = 0.14;
  e.x_end = 0.34;
  e.pitch = 0.2;
  for (auto _ : state) {
    const SwingTrajectory t(adapt_swing(points, e, 0.22));
    benchmark::DoNotOptimize(t.points().w.data());
  }
}
BENCHMARK(ssta_one_step)->Unit(benchmark::kMicrosecond);

// An environment change while walking: OnlineWalk one second into a 3 m walk towards exp1's
// box, told the box moved by 1 cm (alternately there and back, so every call is a change):
// the controller's environment updated and SSTA re-planning the footsteps not yet committed.
void replan_after_change(benchmark::State& state) {
  const Lola& l = lola();
  WalkOptions options;
  options.controller = rca_controller_options();
  OnlineWalk walk(l.model, l.collision, 3.0, 0.3, options);
  const auto box = [](double x) {
    return Obstacle{1, {geometry::Ssv::line({x, -0.392, 0.07}, {x, -0.042, 0.07}, 0.10)}};
  };
  walk.set_obstacles({box(1.8)});
  while (walk.time() < 1.0) walk.step();
  int k = 0;
  for (auto _ : state) {
    walk.set_obstacles({box(1.8 + 0.01 * (++k % 2))});
  }
  state.counters["adopted"] = walk.replans().back().adopted ? 1.0 : 0.0;
}
BENCHMARK(replan_after_change)->Unit(benchmark::kMicrosecond);

// An obstacle appearing on a committed foothold while the robot walks (footstep 3's swing just
// begun): OnlineWalk takes back the unbegun footsteps, SSTA plans again and the pattern generator
// re-plans the phase under way from the next cycle. The walk up to that instant is rebuilt
// outside the timing for every iteration.
void replan_withdraw(benchmark::State& state) {
  const Lola& l = lola();
  WalkOptions options;
  options.controller = rca_controller_options();
  int withdrawn = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto walk = std::make_unique<OnlineWalk>(l.model, l.collision, 3.0, 0.3, options);
    while (!(walk->swinging() && walk->current_step() == 3)) {
      if (!walk->step()) {
        state.SkipWithError("the walk ended before footstep 3");
        return;
      }
    }
    const double x = walk->committed().at(5).target.x;
    std::vector<Obstacle> box{
        {1, {geometry::Ssv::line({x, -0.392, 0.07}, {x, -0.042, 0.07}, 0.10)}}};
    state.ResumeTiming();
    walk->set_obstacles(std::move(box));
    state.PauseTiming();
    withdrawn = walk->replans().back().withdrawn;
    walk.reset();
    state.ResumeTiming();
  }
  state.counters["withdrawn"] = withdrawn;
}
BENCHMARK(replan_withdraw)->Unit(benchmark::kMillisecond)->Iterations(20);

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
