#pragma once

/// @file
/// Step sequence planner: high-level commands (walk a distance, turn, side-step, stop) to
/// footsteps within the robot's limits, one footstep at a time.

#include <deque>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "walking/footstep.hpp"

namespace hurdle::walking {

/// The robot's stepping limits. Defaults are estimates for a 1.8 m biped (Lola-sized). Lengths
/// are measured in the stance foot's sole frame: the step length is the forward offset of the
/// landing sole centre, the step width its lateral offset, the turn the yaw difference.
struct StepLimits {
  double max_step_length = 0.45;     ///< forward [m]
  double max_backward_step = 0.20;   ///< backward [m]
  double nominal_step_width = 0.18;  ///< between the sole centres when walking [m]
  double min_step_width = 0.16;      ///< [m]
  double max_step_width = 0.36;      ///< [m]
  double max_lateral_step = 0.15;    ///< side-step per step, beyond the nominal width [m]
  double max_turn = 0.35;            ///< yaw per step [rad] (20 degrees)
  double step_height = 0.05;         ///< default apex of the swing sole above the floor [m]
  double max_step_height = 0.25;     ///< [m]
  double step_time = 1.0;            ///< default (the paper's) [s]
  double min_step_time = 0.5;        ///< [s]
  double max_step_time = 3.0;        ///< [s]
  double foot_length = 0.22;         ///< sole rectangle (estimate) [m]
  double foot_width = 0.14;          ///< [m]
  double min_foot_clearance = 0.01;  ///< between the two sole rectangles [m]
  /// Throws std::invalid_argument naming the limit, the expected range and the value.
  void validate() const;
};

/// A high-level command. Use the named constructors.
struct WalkCommand {
  enum class Kind { kWalk, kTurn, kSide, kStop };
  Kind kind = Kind::kStop;
  double distance = 0.0;              ///< kWalk: forward [m], >= 0; kSide: lateral [m], + = left
  double velocity = 0.0;              ///< kWalk: [m/s]; the step length is velocity x step time
  double step_length = 0.0;           ///< kWalk, if velocity is 0: the longest step to use [m]
  double angle = 0.0;                 ///< kTurn: [rad], + = counter-clockwise (left)
  std::optional<double> step_height;  ///< overrides StepLimits::step_height [m]
  std::optional<double> step_time;    ///< overrides StepLimits::step_time [s]

  /// Walk `distance` forward at `velocity`: steps of velocity x step time, the distance split
  /// into equal steps no longer than that.
  static WalkCommand walk(double distance, double velocity);
  /// Walk `distance` forward in equal steps no longer than `step_length`.
  static WalkCommand walk_steps(double distance, double step_length);
  /// Turn on the spot by `angle` (the turning-side foot leads, the other closes).
  static WalkCommand turn(double angle);
  /// Step sideways by `distance` (+ = left; the leading foot opens, the other closes).
  static WalkCommand side(double distance);
  /// Bring the feet side by side.
  static WalkCommand stop();
};

/// Plans footsteps from commands. The planner keeps a path frame P (between the feet, heading
/// along the walk); each footstep puts the swing sole half the nominal width beside P. Walking
/// advances P by one step length per step (alternating feet), turning rotates it and side steps
/// shift it (leading foot first, the other closes, which may move one foot twice in a row; a
/// turning lead foot lands wider by what its inner heel corner swings inwards, and steps back to
/// the nominal width after the last pair).
/// Before a turn, a side step and at a stop the trailing foot closes, so walks end with the feet
/// side by side. Every footstep is checked against the limits.
class StepPlanner {
 public:
  /// Starts standing with the soles at `left` and `right` (validated: finite, within the limits
  /// of a stance). The first walking step is made with `first_swing`.
  explicit StepPlanner(const StepLimits& limits = {}, FootPose left = {0.0, 0.09, 0.0},
                       FootPose right = {0.0, -0.09, 0.0}, Side first_swing = Side::kRight);

  /// Queues a command after validating it. Throws std::invalid_argument naming the command, what
  /// was expected and what came (NaN or infinite values, negative distances or times, a step
  /// longer or higher than the limits where splitting cannot help, as a velocity that needs too
  /// long a step).
  void add(const WalkCommand& command);
  /// The next footstep, or nothing when every queued command is done. O(1).
  std::optional<Footstep> next();
  /// All footsteps of `commands` followed by a stop.
  std::vector<Footstep> plan(std::span<const WalkCommand> commands);

  /// The feet after the footsteps returned so far.
  const FootPose& foot(Side s) const { return feet_[index(s)]; }
  const StepLimits& limits() const { return limits_; }

  /// Checks a footstep against the limits with the other foot standing at `stance`. Throws
  /// std::invalid_argument "<context>: <what> must be in [lo, hi] <unit>, got <value>".
  static void check(const StepLimits& limits, const Footstep& step, const FootPose& stance,
                    const std::string& context);

 private:
  struct Active {
    WalkCommand command;
    int steps = 0;       // footsteps still to make (walk: steps; side: 2 per pair; turn: 2 per
                         // pair and the lead foot's realignment)
    int total = 0;       // footsteps of the command
    double delta = 0.0;  // per step (walk: length) or per pair (turn: angle, side: shift)
    Side lead = Side::kLeft;
    double height = 0.0;
    double time = 0.0;
  };
  Footstep make(Side swing, double height, double time, double extra_width = 0.0) const;

  StepLimits limits_;
  FootPose feet_[2];
  FootPose path_;  // P
  Side next_swing_;
  bool staggered_ = false;
  std::deque<Active> queue_;
  std::optional<Active> active_;
  int count_ = 0;
};

}  // namespace hurdle::walking
