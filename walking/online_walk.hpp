#pragma once

/// @file
/// A straight walk along +x of W run one 2 ms control cycle at a time, whose future may change
/// while it walks: the environment is set as it becomes known (e.g. from perception), RCA reacts
/// from the next cycle and SSTA re-plans the footsteps not yet committed to the pattern
/// generator (Hildebrandt et al., real-time 3D collision avoidance for Lola, IROS 2014: SSTA
/// once per step, RCA every cycle).
///
/// Committed footsteps: the walking pattern generator (Kajita et al. 2003 preview control) plans
/// a phase only once the ZMP reference is final two preview horizons past its end, so footsteps
/// are queued lazily, only when plan_step() needs more, and a queued footstep stays as it is
/// (its swing can change until its phase is planned) unless an environment change puts an
/// obstacle in its way: then the committed footsteps not yet begun are taken back (the generator
/// rewinds to the next cycle, the CoM going on continuously) and SSTA plans again from the foot
/// under way. An overcome pair (the two steps over or around one obstacle) is queued together.

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "walking/collision_model.hpp"
#include "walking/rmrc.hpp"
#include "walking/robot_model.hpp"
#include "walking/ssta.hpp"
#include "walking/walk.hpp"
#include "walking/walking_pattern.hpp"

namespace hurdle::walking {

/// One SSTA re-plan of OnlineWalk.
struct ReplanRecord {
  double t = 0.0;        ///< walk time of the change [s]
  /// Wall time of the re-plan [ms]: SSTA and the checks, and after a withdrawal the pattern
  /// generator's new plan of the phase under way.
  double time_ms = 0.0;
  int committed = 0;     ///< footsteps queued in the generator then
  bool adopted = false;  ///< the new future was taken
  int planned = 0;       ///< footsteps SSTA planned after the committed ones
  /// Committed footsteps not yet begun that were taken back (the generator rewound) because
  /// one of them met an obstacle: `committed` counts them, the plan starts before them.
  int withdrawn = 0;
  std::string stop;      ///< SSTA's stop reason of the new plan (it ends before an obstacle)
  std::string conflict;  ///< why not (empty if adopted)
};

/// What OnlineWalk adds to WalkOptions.
struct OnlineWalkOptions {
  /// [rad] the head_tilt joint's angle in the posture the controller holds (positive tilts the
  /// head up; lola.urdf's head camera looks 33 degrees down at 0), if the model has that joint.
  double head_tilt = 0.0;
  /// [rad/s] how fast the held head tilt follows look() (the posture the null space tracks):
  /// well below the joint's 6 rad/s, so that the head's motion stays smooth
  double head_tilt_rate = 1.0;
  /// When SSTA's plan ends before an obstacle it finds too large, the robot marks time (steps in
  /// place, feet side by side) up to this many steps before it stops for good, so that a model
  /// that shrinks as the camera sees more of the obstacle can still let it on.
  int wait_steps = 0;
  /// [m] ... but not when the feet already stand more than this past where the plan stops them
  /// in front of the obstacle (SstaPlan::stop_overrun: its model grew or came nearer after they
  /// were committed): a foot lifted there, its shank leaning over the model, is pushed away by
  /// RCA as far as the joints go (perception suite seed 54: feet 9 cm past the stop before a
  /// 0.49 m model, an ankle's flexion at its hardware limit). The robot stands.
  double wait_overrun = 0.05;
  void validate() const;  ///< throws std::invalid_argument naming the bad field
};

class OnlineWalk {
 public:
  /// Walks `distance` [m] along +x in steps of at most `step_length` from feet side by side at
  /// x = 0 (as run_obstacle_walk), with no obstacles known. options.obstacle_events are not used
  /// (set_obstacles() replaces them). The robot settles on its first reference here. Throws
  /// std::invalid_argument like run_obstacle_walk, and for a head tilt outside the joint's
  /// software limits.
  OnlineWalk(const RobotModel& model, const CollisionModel& collision, double distance,
             double step_length, const WalkOptions& options, const OnlineWalkOptions& online = {});
  ~OnlineWalk();
  OnlineWalk(const OnlineWalk&) = delete;
  OnlineWalk& operator=(const OnlineWalk&) = delete;

  /// The environment as now known (SSVs in W; ids stable across calls). Differences to the last
  /// call are added, changed or removed in the controller (RCA, from the next cycle) and, with
  /// SSTA on and the walk not stopped, SSTA re-plans the footsteps not yet committed: adopted when
  /// the committed ones stay clear of the obstacles they were committed without (their unplanned
  /// swings refreshed for the models as now known); otherwise the walk stops after the committed
  /// footsteps (report().ssta_stop_reason says why; RCA still
  /// guards the swings). Allocates; call it between cycles. Throws std::invalid_argument on an
  /// obstacle without SSVs or a non-finite SSV.
  void set_obstacles(std::vector<Obstacle> obstacles);

  /// Turns the held head tilt towards `head_tilt` [rad] at OnlineWalkOptions::head_tilt_rate
  /// (the head is in RMRC's null space: the tasks do not move). Allocates nothing. Throws
  /// std::invalid_argument if the model has no head_tilt joint or the angle is outside its
  /// software limits.
  void look(double head_tilt);
  /// The tilt look() aims at, and the one the posture holds now [rad].
  double head_tilt_target() const { return head_target_; }
  double head_tilt_held() const { return head_held_; }

  /// One control cycle. Returns false (and does nothing) once the walk is over: its last sample
  /// done or the controller stopped the robot. No heap allocation unless the generator plans a
  /// new phase this cycle.
  bool step();
  bool over() const { return over_; }
  /// The time of the next cycle [s] (0 before the first).
  double time() const;
  /// The robot now (at the start of the next cycle) and its kinematics (computed on each call:
  /// the head camera's pose at a frame's instant).
  const RobotState& state() const;
  const KinematicsData& kinematics() const;
  const RmrcController& controller() const { return *controller_; }
  /// Footsteps committed to the pattern generator so far, and those SSTA plans after them.
  const std::vector<Footstep>& committed() const { return committed_; }
  const std::vector<Footstep>& pending() const { return pending_; }
  /// The footstep whose phase the last cycle ran (-1 before the first footstep's, the number of
  /// footsteps after the last) and whether its swing foot was in the air then.
  int current_step() const { return current_step_; }
  bool swinging() const { return swinging_; }
  /// True if a cycle planned a pattern phase (and so may have allocated) in the last step().
  bool planned_last_step() const { return planned_last_; }
  const std::vector<ReplanRecord>& replans() const { return replans_; }
  /// The report so far (finish() completes it).
  const WalkReport& report() const { return log_.report; }

  /// Ends the walk where it is and returns the log, with the same report as run_obstacle_walk
  /// plus the re-plan times (WalkReport::replan_*). The log's footsteps are the committed ones,
  /// its edits theirs, its obstacles SSTA's latest decision per obstacle (ObstaclePlan) and its
  /// obstacle models the environment last set. Call once.
  WalkLog finish();

 private:
  void replan(double t);
  bool plan_ahead();  // plans until the next cycle's sample exists; false once the walk is done
  bool feed();  // queues one unit of pending footsteps or finishes; false if nothing changed
  void queue(std::size_t pending_index);
  bool step_planned(int i) const { return planned_phases_ > i + 1; }
  void stop(const std::string& reason);
  // The last cycle's least robot-obstacle distance lies within RCA's activation distance, and
  // its obstacle is the one `plan` stops before.
  bool near_stop(const SstaPlan& plan) const;
  // Left and right foot after the first n committed footsteps (all by default).
  std::array<FootPose, 2> start_feet(std::size_t n = static_cast<std::size_t>(-1)) const;
  // The first committed footstep in conflict with the obstacles (set to its index; -1 if none)
  // and why. Footsteps from `unstarted` on can still be taken back, so any obstacle counts for
  // them, also one they were planned with that has since moved or grown onto them.
  std::string check_committed(const std::vector<Obstacle>& obstacles,
                              std::vector<SwingEdit>& refreshed, std::size_t unstarted,
                              int* at) const;
  // Takes back the committed footsteps from `first` on (their phases not begun): the generator
  // re-plans from the next cycle's sample.
  void withdraw(std::size_t first);

  const RobotModel& model_;
  const CollisionModel& collision_;
  WalkOptions options_;
  double distance_ = 0.0, step_length_ = 0.0;
  bool ssta_ = true;
  WalkingPatternGenerator generator_;
  std::unique_ptr<RmrcController> controller_;

  std::vector<Footstep> committed_;
  std::vector<SwingEdit> committed_edits_;
  std::vector<SwingSupportPoints> default_points_;  // each committed swing before its edit
  std::vector<Footstep> pending_;
  std::vector<SwingEdit> pending_edits_;
  std::size_t next_pending_ = 0;
  bool finished_ = false;  // generator_.finish() called
  int planned_phases_ = 0;
  std::size_t next_sample_ = 0;
  int current_step_ = -1;  // the footstep of the last cycle's sample (-1 before the first)
  bool swinging_ = false;  // that sample was in a single support
  bool over_ = false;
  bool planned_last_ = false;
  bool stopped_ = false;           // SSTA stopped the walk: no more re-plans
  bool plan_stops_early_ = false;  // the adopted plan ends before a too-large obstacle
  int waits_left_ = 0;
  double stop_overrun_ = 0.0;  // SstaPlan::stop_overrun of the adopted plan
  double wait_overrun_ = 0.05;
  int head_joint_ = -1;  // the head_tilt joint, if the model has one
  double head_target_ = 0.0, head_held_ = 0.0, head_rate_ = 1.0;
  bool finished_log_ = false;  // finish() was called
  std::unique_ptr<KinematicsData> kin_;

  std::vector<Obstacle> obstacles_;
  // Per obstacle id: the footsteps committed when it first became known (those before it were
  // planned without it).
  std::map<geometry::ObstacleId, std::size_t> known_since_;
  std::vector<ObstaclePlan> decisions_;  // latest per obstacle group, by first id
  std::vector<ReplanRecord> replans_;
  WalkLog log_;
  std::size_t recorded_ = 0;  // log_.samples/states in use (they are presized)
  bool in_contact_ = false;
  std::vector<double> cycle_times_, rca_times_;
};

}  // namespace hurdle::walking
