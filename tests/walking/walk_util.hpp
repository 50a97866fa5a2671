#pragma once

// Shared helpers for the walking tests: the Lola model files from the source tree, a seeded
// random configuration, a planned walk from commands, error extraction.

#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "walking/collision_model.hpp"
#include "walking/kinematics.hpp"
#include "walking/robot_model.hpp"
#include "walking/step_planner.hpp"
#include "walking/walking_pattern.hpp"

namespace hurdle::walking::test {

/// Heap allocations counted (global operator new and, outside sanitizer builds, malloc) while
/// counting is on; defined with the counting hooks in rmrc_test.cpp.
long allocation_count();
void count_allocations(bool on);

inline const RobotModel& lola() {
  static const RobotModel model = RobotModel::from_urdf_file(default_model_dir() + "/lola.urdf");
  return model;
}

inline const CollisionModel& lola_collision() {
  static const CollisionModel model =
      CollisionModel::from_json_file(default_model_dir() + "/lola_collision.json", lola());
  return model;
}

/// Joint angles uniform within the software limits, a random base pose.
inline RobotState random_state(const RobotModel& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  RobotState s;
  s.q.resize(model.joint_count());
  for (int j = 0; j < model.joint_count(); ++j) {
    const Joint& joint = model.joint(j);
    s.q[j] = joint.soft_lower + u(rng) * (joint.soft_upper - joint.soft_lower);
  }
  const Eigen::Vector3d axis = Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
  s.X_WB.linear() = Eigen::AngleAxisd(2.0 * u(rng), axis.normalized()).toRotationMatrix();
  s.X_WB.translation() = Eigen::Vector3d(u(rng), u(rng), 1.0 + u(rng));
  return s;
}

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
