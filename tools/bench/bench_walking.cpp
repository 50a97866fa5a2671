// Walking benchmarks: planning one step (the next footstep from the step planner and the walking
// pattern of that step: ZMP reference, both preview passes, three-mass ZMP, swing feet, 500
// samples at 2 ms), a whole 10-step plan from a command, and the preview gains.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <string>

#include "tools/bench/summary_reporter.hpp"
#include "walking/step_planner.hpp"
#include "walking/walking_pattern.hpp"

namespace {

using namespace hurdle::walking;

constexpr FootPose kLeft{0.0, 0.09, 0.0}, kRight{0.0, -0.09, 0.0};

// A long straight walk, planned step by step in steady state: each iteration takes the next
// footstep from the planner, queues it and plans one phase (one 1 s step). The generator keeps
// the footsteps 2 preview horizons ahead (4 steps). Every 40 steps the walk restarts outside the
// timed region, so the buffers stay within what reset() reserved.
void plan_step_with(benchmark::State& state, int passes) {
  WalkingOptions options;
  options.correction_passes = passes;
  WalkingPatternGenerator g(options);
  StepPlanner planner;
  auto restart = [&] {
    planner = StepPlanner();
    planner.add(WalkCommand::walk(1000.0, 0.3));
    g.reset(kLeft, kRight, 64);
    // Prime: queue footsteps until the start phase and the first steps can be planned.
    while (g.plan_step().empty()) g.add_footstep(*planner.next());
    for (int i = 0; i < 3; ++i) {
      while (g.plan_step().empty()) g.add_footstep(*planner.next());
    }
  };
  restart();
  int planned = 0;
  std::size_t samples = 0;
  for (auto _ : state) {
    if (planned == 40) {
      state.PauseTiming();
      restart();
      planned = 0;
      state.ResumeTiming();
    }
    std::span<const TaskSample> out;
    while ((out = g.plan_step()).empty()) g.add_footstep(*planner.next());
    samples += out.size();
    benchmark::DoNotOptimize(out.back().p_WCm.data());
    ++planned;
  }
  state.counters["samples_per_step"] =
      static_cast<double>(samples) / static_cast<double>(state.iterations());
}
void plan_step(benchmark::State& state) { plan_step_with(state, 1); }
void plan_step_two_passes(benchmark::State& state) { plan_step_with(state, 2); }
BENCHMARK(plan_step)->Unit(benchmark::kMicrosecond);
BENCHMARK(plan_step_two_passes)->Unit(benchmark::kMicrosecond);

// The paper's experiment length: a command to 10 footsteps (9 steps of 0.3 m and the closing step)
// and their whole walking pattern (start, steps, end: 7,350 samples).
void plan_ten_steps(benchmark::State& state) {
  WalkingPatternGenerator g;
  const WalkCommand cmd[] = {WalkCommand::walk_steps(2.7, 0.3)};
  for (auto _ : state) {
    StepPlanner planner;
    const std::vector<Footstep> steps = planner.plan(cmd);
    g.reset(kLeft, kRight, static_cast<int>(steps.size()));
    for (const Footstep& s : steps) g.add_footstep(s);
    g.finish();
    while (!g.done()) g.plan_step();
    benchmark::DoNotOptimize(g.samples().back().p_WCm.data());
  }
}
BENCHMARK(plan_ten_steps)->Unit(benchmark::kMillisecond);

// Start-up cost: the Riccati solution and 800 preview gains at 2 ms.
void preview_gains_2ms(benchmark::State& state) {
  const PreviewOptions o;
  for (auto _ : state) {
    PreviewGains g = preview_gains(o);
    benchmark::DoNotOptimize(g.Gd.data());
  }
}
BENCHMARK(preview_gains_2ms)->Unit(benchmark::kMicrosecond);

// One summary line: `label`, the median `ns` in us, whether it is under `target_us` (written
// `target`), and its ratio to `peer_ns` (named `peer`) when that benchmark ran too.
void print_against(const char* label, double ns, double target_us, const char* target,
                   double peer_ns = 0.0, const char* peer = nullptr) {
  std::printf("  %-48s%8.2f us   target < %s: %s", label, ns / 1e3, target,
              ns < target_us * 1e3 ? "met" : "MISSED");
  if (peer != nullptr && peer_ns > 0) std::printf("   (%.2fx %s)", ns / peer_ns, peer);
  std::printf("\n");
}

void print_summary(const hurdle::bench::SummaryReporter& reporter) {
  const double step = reporter.ns("plan_step"), ten = reporter.ns("plan_ten_steps");
  const double gains = reporter.ns("preview_gains_2ms");
  const double two = reporter.ns("plan_step_two_passes");
  std::printf(
      "\nWalking pattern generation (2 ms samples, 1.6 s preview, three-mass correction):\n");
  if (step > 0) {
    std::printf(
        "  plan one step (planner + pattern, 500 samples)  %8.1f us   target < 1000 us: %s"
        "   (seed: 20 ms)\n",
        step / 1e3, step < 1e6 ? "met" : "MISSED");
  }
  if (two > 0) {
    std::printf(
        "  plan one step, two correction passes            %8.1f us   target < 1000 us: %s\n",
        two / 1e3, two < 1e6 ? "met" : "MISSED");
  }
  if (ten > 0) {
    std::printf("  whole 10-step plan (7,350 samples)              %8.2f ms\n", ten / 1e6);
  }
  if (gains > 0) {
    std::printf("  preview gains (Riccati + 800 gains)             %8.1f us\n", gains / 1e3);
  }
  // The control cycle's benchmarks are registered from bench_walking_cycle.cpp.
  const double cycle = reporter.ns("control_cycle");
  if (cycle > 0) {
    std::printf("\nControl cycle (RMRC, bench_walking_cycle.cpp):\n");
    print_against("one 2 ms cycle", cycle, 20.0, "20 us");
  }
  const double rca = reporter.ns("rca_cycle_10_obstacles");
  if (rca > 0) {
    print_against("one cycle with RCA, 10 obstacles near the foot", rca, 30.0, "30 us", cycle,
                  "the plain cycle");
  }
  const double ssta = reporter.ns("ssta_exp1"), one = reporter.ns("ssta_one_step");
  const double replan = reporter.ns("replan_after_change");
  const double withdraw = reporter.ns("replan_withdraw");
  if (ssta > 0 || one > 0 || replan > 0 || withdraw > 0) std::printf("\nSSTA:\n");
  if (ssta > 0) print_against("exp1 walk (decision, 11 footsteps, checks)", ssta, 1000.0, "1000 us");
  if (one > 0) {
    print_against("one step's swing over a box (points + quintic)", one, 1000.0, "1000 us");
  }
  if (replan > 0) {
    print_against("re-plan after an environment change (OnlineWalk)", replan, 2e4, "20 ms", ssta,
                  "SSTA for the exp1 walk");
  }
  if (withdraw > 0) {
    print_against("re-plan taking back committed footsteps",
                  withdraw, 2e4, "20 ms", replan > 0 ? replan : ssta,
                  replan > 0 ? "the plain re-plan" : "SSTA for the exp1 walk");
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
