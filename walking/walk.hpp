#pragma once

/// @file
/// A whole walk of the simulated kinematic Lola: commands -> footsteps (StepPlanner) -> ideal
/// task-space reference w0 every 2 ms (WalkingPatternGenerator) -> joint motion (RmrcController),
/// with the measures the walk is judged by.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "walking/collision_model.hpp"
#include "walking/rmrc.hpp"
#include "walking/robot_model.hpp"
#include "walking/ssta.hpp"
#include "walking/step_planner.hpp"
#include "walking/walking_pattern.hpp"

namespace hurdle::walking {

/// Lola's nominal posture (knees bent 40 degrees, arms slightly out): the posture cost's target
/// and the start of every walk.
Eigen::VectorXd nominal_posture(const RobotModel& model);

/// The three-mass model of `model` at the nominal posture: the legs' masses (every body below a
/// hip) at their centre of mass relative to the sole, the rest as the torso; and the CoM height
/// above the soles. Written into `pattern` (torso_mass, leg_mass, p_FLeg, com_height).
void set_three_mass_model(const RobotModel& model, WalkingOptions& pattern);

/// The controller's reference for one pattern sample: soles and CoM as planned; the upper body
/// upright, facing the mean yaw of the feet.
TaskReference to_task_reference(const TaskSample& sample);

/// The step limits of the Lola model's plain steps, tighter than StepLimits' generic defaults
/// where the model cannot follow them: steps up to 0.35 m, swing heights up to 0.10 m. Measured
/// with `hurdle walk` when the CoM stood 0.88 m above the soles and the swing feet were held
/// flat: steps of 0.40 m made the multi-body ZMP leave the support polygon at touch-down (front
/// knee nearly straight) and 0.45 m passed the knee's software limit; swing heights of 0.12 m
/// passed the ankle's software flexion limit (-44 degrees). Steps over or around an obstacle
/// (lower CoM, pitched swing foot) have SSTA's own limits (SstaOptions::max_overcome_step,
/// max_over_height).
StepLimits lola_step_limits();

/// Which of the paper's two avoidance methods a walk among obstacles uses.
enum class Avoidance { kNone, kSsta, kRca, kBoth };
const char* to_string(Avoidance a);
/// "none", "ssta", "rca" or "both"; throws std::invalid_argument naming the choices.
Avoidance avoidance_from_string(const std::string& s);

/// The controller settings of RCA walks (RcaOptions enabled).
ControllerOptions rca_controller_options();

/// A change of the environment during a walk, applied at the first cycle at or after t: the
/// obstacle is added, changed (its SSVs replaced) or removed. SSTA does not re-plan on it (the
/// footsteps stay); RCA reacts from the next cycle.
struct ObstacleEvent {
  enum class Kind { kAdd, kUpdate, kRemove };
  double t = 0.0;  ///< [s]
  Kind kind = Kind::kAdd;
  Obstacle obstacle;  ///< kRemove: only the id counts
};

struct WalkOptions {
  StepLimits limits = lola_step_limits();
  std::vector<ObstacleEvent> obstacle_events;
  Avoidance avoidance = Avoidance::kBoth;
  SstaOptions ssta;
  WalkingOptions pattern;
  /// true: the three-mass model's leg and torso masses, leg CoM offset and CoM height in
  /// `pattern` are replaced by those of the robot model's nominal posture
  /// (set_three_mass_model) when the walk starts; false: `pattern`'s are used as given.
  bool three_mass_from_model = true;
  ControllerOptions controller;
  /// The walk stops (safely: the robot holds its posture) when the task error exceeds this [m],
  /// e.g. when a reference leaves the legs' reach.
  double stop_task_error = 0.01;
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// One control cycle of the walk.
struct WalkSample {
  double t = 0.0;
  TaskReference ideal;     ///< w0(t)
  TaskReference achieved;  ///< w(q(t))
  Eigen::Vector2d zmp_ref = Eigen::Vector2d::Zero();
  Eigen::Vector2d zmp = Eigen::Vector2d::Zero();  ///< three-mass ZMP of the planned motion
  double zmp_margin = 0.0;  ///< signed distance of `zmp` inside the support polygon [m]
  /// ZMP of the achieved motion of the whole model (every body a point mass at its CoM,
  /// accelerations by central differences of the recorded states) and its margin.
  Eigen::Vector2d zmp_achieved = Eigen::Vector2d::Zero();
  double zmp_achieved_margin = 0.0;
  bool double_support = true;
  TaskReference modified;  ///< w1: the reference tracked (w0 changed by RCA)
  int step = -1;           ///< the footstep whose phase this is (TaskSample::step)
  CycleReport cycle;
  double min_obstacle_distance = 1e9;  ///< least robot-obstacle SSV distance at the cycle's start
  int closest_segment = -1;            ///< its robot segment (CollisionModel::segments)
  geometry::ObstacleId closest_obstacle = 0;
  Eigen::Vector3d closest_p_W = Eigen::Vector3d::Zero();  ///< its witness on the robot
  double cycle_time_us = 0.0;
};

struct WalkReport {
  bool completed = false;  ///< false: a cycle failed and the robot stopped (see stop_reason)
  std::string stop_reason;
  int steps = 0;
  double duration_s = 0.0;
  double max_task_error_m = 0.0;
  double max_task_error_rad = 0.0;
  double min_self_distance_m = 0.0;
  double min_joint_limit_margin_rad = 0.0;  ///< inside the software limits
  double min_zmp_margin_m = 0.0;            ///< three-mass ZMP of the planned motion
  double min_achieved_zmp_margin_m = 0.0;   ///< multi-body ZMP of the achieved motion
  double final_com_speed_mps = 0.0;         ///< achieved CoM speed over the last 100 ms
  double cycle_time_us = 0.0;               ///< median wall time of one control cycle
  double cycle_time_max_us = 0.0;
  double planning_time_ms = 0.0;  ///< footsteps and pattern of the whole walk
  // Among obstacles. The walk fills in the SSV distances of the collision model against the
  // obstacle models; a ground-truth check (pipeline::check_ground_truth) may replace them with
  // the true geometry's and says so in min_clearance_source.
  bool reached_goal = true;         ///< false: SSTA stopped the robot before an obstacle
  std::string ssta_stop_reason;     ///< why SSTA stopped it
  double min_clearance_m = 1e9;     ///< least robot-obstacle distance over the walk
  int contact_cycles = 0;           ///< cycles in contact
  int collisions = 0;               ///< contact events (runs of contact cycles)
  std::string min_clearance_source = "SSV distance of the collision model";
  double ssv_min_clearance_m = 1e9;  ///< least robot-obstacle SSV distance, always
  int ssv_contact_cycles = 0;        ///< cycles with an SSV distance below 0, always
  double min_floor_clearance_m = 1e9;  ///< ground truth: least height of a non-stance solid
  double rca_cycle_time_us = 0.0;   ///< median control cycle while RCA modified a swing
  double ssta_time_ms = 0.0;        ///< SSTA for the whole walk
  /// OnlineWalk: SSTA re-plans on environment changes, their median and longest wall time [ms]
  /// (Hildebrandt et al.'s budget for SSTA: 10 control cycles, 20 ms).
  int replans = 0;
  double replan_time_ms = 0.0;
  double replan_time_max_ms = 0.0;
  std::array<double, 2> max_swing_height_m{0.0, 0.0};   ///< achieved sole height, per foot
  std::array<double, 2> max_lateral_shift_m{0.0, 0.0};  ///< |achieved - ideal y|, per foot
  std::array<double, 2> max_rca_shift_m{0.0, 0.0};      ///< |w1 - w0| of the sole, per foot
  /// Where the clearance was least: time, robot link, obstacle and the robot's witness point.
  double closest_t = 0.0;
  std::string closest_link;
  geometry::ObstacleId closest_obstacle = 0;
  Eigen::Vector3d closest_p_W = Eigen::Vector3d::Zero();
};

struct WalkLog {
  std::vector<Footstep> footsteps;
  std::vector<SwingEdit> edits;          ///< SSTA's change of each footstep's swing
  std::vector<ObstaclePlan> obstacles;   ///< SSTA's decisions
  std::vector<Obstacle> obstacle_models;  ///< the obstacles walked among (SSVs)
  std::vector<WalkSample> samples;
  std::vector<RobotState> states;  ///< base pose and joint angles at each sample
  WalkReport report;
};

/// Plans and runs the walk. Throws std::invalid_argument for commands or options the planner or
/// the controller reject (unreachable steps, NaN), before the robot moves.
WalkLog run_walk(const RobotModel& model, const CollisionModel& collision,
                 const std::vector<WalkCommand>& commands, const WalkOptions& options);

/// Walks `distance` [m] straight ahead (+x) in steps of at most `step_length` among `obstacles`
/// (SSVs in W), with the avoidance options.avoidance selects: SSTA plans the footsteps and swings
/// (without it, the step planner's plain steps); RCA modifies the swing feet every cycle (without
/// it, the controller tracks w0). Throws std::invalid_argument like run_walk.
WalkLog run_obstacle_walk(const RobotModel& model, const CollisionModel& collision,
                          double distance, double step_length, std::vector<Obstacle> obstacles,
                          const WalkOptions& options);

/// Plans and runs given footsteps (with their swing edits, one per footstep or none).
WalkLog walk_footsteps(const RobotModel& model, const CollisionModel& collision,
                       std::vector<Footstep> footsteps, std::vector<SwingEdit> edits,
                       std::vector<Obstacle> obstacles, const WalkOptions& options);

/// Writes trajectories.csv, joints.csv and report.json into `dir` (created if missing).
/// Throws std::runtime_error naming a file that cannot be written.
void write_walk(const WalkLog& log, const RobotModel& model, const std::string& dir);

}  // namespace hurdle::walking
