#pragma once

/// @file
/// Feet and footsteps on the floor, shared by the step planner and the walking pattern generator.

namespace hurdle::walking {

/// A foot. The value indexes per-foot arrays (TaskSample::p_WF).
enum class Side : int { kLeft = 0, kRight = 1 };

inline Side other(Side s) { return s == Side::kLeft ? Side::kRight : Side::kLeft; }
inline int index(Side s) { return static_cast<int>(s); }
inline const char* name(Side s) { return s == Side::kLeft ? "left" : "right"; }

/// A foot flat on the floor: its sole frame origin (the centre of the sole rectangle) and yaw.
struct FootPose {
  double x = 0.0;    ///< [m], W
  double y = 0.0;    ///< [m], W
  double yaw = 0.0;  ///< about +z from W's x [rad]
};

/// One step: the swing foot leaves its pose, swings through single support and lands on
/// `target`; a double support follows. step_time = single support + double support.
struct Footstep {
  Side swing = Side::kRight;  ///< the foot that moves
  FootPose target;            ///< where its sole lands
  double step_height = 0.05;  ///< apex of the sole above the floor [m]
  double step_time = 1.0;     ///< [s]
};

}  // namespace hurdle::walking
