#pragma once

// Shared helpers for the walking tests: a planned walk from commands, error extraction.

#include <stdexcept>
#include <string>
#include <vector>

#include "walking/step_planner.hpp"
#include "walking/walking_pattern.hpp"

namespace hurdle::walking::test {

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  } catch (const std::logic_error& e) {
    return std::string("logic_error: ") + e.what();
  }
  return "(no exception)";
}

/// Footsteps of the commands from the default standing pose (feet at y = +-0.09).
inline std::vector<Footstep> footsteps(std::vector<WalkCommand> commands,
                                       const StepLimits& limits = {}) {
  StepPlanner planner(limits);
  return planner.plan(commands);
}

/// Plans the whole walk: every footstep queued first, then phase by phase.
inline void plan_all(WalkingPatternGenerator& g, const std::vector<Footstep>& steps) {
  g.reset({0.0, 0.09, 0.0}, {0.0, -0.09, 0.0}, static_cast<int>(steps.size()));
  for (const Footstep& s : steps) g.add_footstep(s);
  g.finish();
  while (!g.done()) {
    if (g.plan_step().empty()) throw std::runtime_error("plan_all: the generator stalled");
  }
}

/// The default test walk: 9 steps of 0.3 m and the closing step, 10 footsteps.
inline std::vector<Footstep> ten_steps() { return footsteps({WalkCommand::walk_steps(2.7, 0.3)}); }

}  // namespace hurdle::walking::test
