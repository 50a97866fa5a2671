#pragma once

/// @file
/// The pieces of a walk that run_walk and OnlineWalk share: one recorded control cycle, an
/// obstacle event applied to the controller, and the final report. Internal to the walking module
/// (included by its .cpp files only).

#include <vector>

#include "walking/rmrc.hpp"
#include "walking/walk.hpp"
#include "walking/walking_pattern.hpp"

namespace hurdle::walking::internal {

/// The controller's swing context for one pattern sample.
SwingContext swing_context(const TaskSample& s);

/// One 2 ms control cycle on sample `s`: w0 -> (RCA) w1 -> RMRC, recorded into `w` and the state
/// it started from into `state` (assigned: no allocation once `state.q` has the model's size),
/// the walk's running figures updated in `rep`. Returns false when the robot must stop (a failed
/// cycle, a joint at its hardware limit, a task error beyond options.stop_task_error); `rep`'s
/// completed and stop_reason then say why.
bool control_cycle(const WalkingPatternGenerator& generator, const TaskSample& s,
                   RmrcController& controller, const WalkOptions& options, WalkReport& rep,
                   bool& in_contact, WalkSample& w, RobotState& state);

/// Adds, changes or removes the event's obstacle in the controller (from its next cycle); added
/// obstacles are appended to `models`.
void apply_event(RmrcController& controller, const ObstacleEvent& e, std::vector<Obstacle>& models);

/// The achieved multi-body ZMP of every recorded state, the final CoM speed, the duration and
/// the cycle-time figures (sorts the time vectors). `log.samples` must not be empty.
void finish_report(const RobotModel& model, const WalkingPatternGenerator& generator,
                   const WalkOptions& options, std::vector<double>& cycle_times,
                   std::vector<double>& rca_times, WalkLog& log);

}  // namespace hurdle::walking::internal
