#pragma once

/// @file
/// Resolved motion rate control with null-space optimisation (seed equations 7 and 8):
///   qdot = J# wdot - (E - J# J) y,   J# = W^-1 J^T (J W^-1 J^T)^-1,
/// task space w (m = 18): left sole pose (6), right sole pose (6), centre of mass (3) and
/// upper-body orientation (3), all in W. The stance sole's reference is constant, so the swing
/// sole's six coordinates are tracked relative to it; n = 30 > m leaves the pelvis joints, arms
/// and head to the null space, where y is the gradient of a joint-limit/posture cost and of the
/// SSV self-collision cost. wdot gets a closed-loop correction of the task error (drift).

#include <array>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "geometry/collision_environment.hpp"
#include "walking/collision_model.hpp"
#include "walking/kinematics.hpp"
#include "walking/rca.hpp"
#include "walking/robot_model.hpp"

namespace hurdle::walking {

/// Largest number of velocity coordinates the controller supports (Lola: 30).
inline constexpr int kMaxDof = 32;
/// Task dimension m.
inline constexpr int kTaskDim = 18;

using TaskVector = Eigen::Matrix<double, kTaskDim, 1>;
using TaskJacobian = Eigen::Matrix<double, kTaskDim, Eigen::Dynamic, 0, kTaskDim, kMaxDof>;
using DofVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDof, 1>;

/// The task-space reference w0 (or w1) at one instant, all in W.
struct TaskReference {
  std::array<Eigen::Isometry3d, 2> X_WF{Eigen::Isometry3d::Identity(),
                                        Eigen::Isometry3d::Identity()};  ///< soles, 0 left 1 right
  std::array<Eigen::Vector3d, 2> v_WF{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector3d, 2> w_WF{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  Eigen::Vector3d p_WCm = Eigen::Vector3d::Zero(), v_WCm = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_WT = Eigen::Matrix3d::Identity();  ///< upper body (torso)
  Eigen::Vector3d w_WT = Eigen::Vector3d::Zero();
};

struct ControllerOptions {
  double dt = 0.002;  ///< control cycle [s]
  /// Closed-loop correction wdot = wdot0 + gain * error [1/s].
  double position_gain = 100.0, orientation_gain = 100.0;
  /// Weights W: the floating base's six coordinates, the arm and head joints, other joints.
  double base_weight = 1.0, arm_weight = 4.0, joint_weight = 1.0;
  /// Null-space step y = null_space_gain * grad H.
  double null_space_gain = 1.0;
  /// Posture cost 0.5 * posture_weight * sum ((q - q_posture) / range)^2.
  double posture_weight = 20.0;
  /// Joint-limit cost: quadratic in how far a joint is inside the last `limit_buffer` [rad]
  /// before its software limit, scaled by limit_weight.
  /// The cost's curvature times dt (times null_space_gain) must stay below 1, or the null-space
  /// motion overshoots and chatters at the cycle rate; the constructor checks it.
  double limit_buffer = 0.15, limit_weight = 2.0;
  /// Self-collision cost (piecewise cubic and quadratic in the SSV distance d, C2):
  /// s0 (d_a - d)^3 / (3 d_a^2) for 0 <= d < d_a, continued quadratically below 0.
  double self_activation_distance = 0.05, self_cost_scale = 5.0;
  /// Reactive collision avoidance of the swing foot (off by default); its obstacle activation
  /// distance is also the collision environment's culling distance for obstacles.
  RcaOptions rca;
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// What one control cycle measured (at its start, before integrating).
struct CycleReport {
  bool ok = true;                  ///< false: the solve failed and the robot was stopped
  double position_error = 0.0;     ///< largest task position error [m]
  double orientation_error = 0.0;  ///< largest task orientation error [rad]
  double min_self_distance = 0.0;  ///< least SSV self-collision distance [m]
  double min_limit_margin = 0.0;   ///< least distance of a joint inside its software limits
  int min_limit_joint = -1;        ///< the joint of min_limit_margin
  int active_self_pairs = 0;       ///< pairs within the activation distance
  RcaReport rca;                   ///< the swing foot's modification (RCA)
};

/// The controller: a constant model, a preallocated workspace; step() allocates nothing.
class RmrcController {
 public:
  /// Throws std::invalid_argument if the model has more than kMaxDof coordinates, the posture
  /// has the wrong size, or the options are invalid.
  RmrcController(const RobotModel& model, const CollisionModel& collision,
                 const ControllerOptions& options, const RobotState& initial,
                 const Eigen::VectorXd& q_posture);

  /// One control cycle for the reference at the current time: measures the task error,
  /// computes qdot and integrates the state over dt.
  const CycleReport& step(const TaskReference& reference);
  /// The same with reactive collision avoidance: `ideal` is w0; when RCA is enabled and a foot
  /// swings, the controller tracks the modified reference w1 (modified_reference()).
  const CycleReport& step(const TaskReference& ideal, const SwingContext& swing);
  /// The reference tracked by the last step (w1; w0 where RCA did not act).
  const TaskReference& modified_reference() const { return reference_; }

  /// Obstacles in W (SSVs), by id: the collision environment's add, change and remove. They take
  /// effect from the next cycle. Throw like geometry::CollisionEnvironment.
  void add_obstacle(geometry::ObstacleId id, std::vector<geometry::Ssv> ssvs_W);
  void update_obstacle(geometry::ObstacleId id, std::vector<geometry::Ssv> ssvs_W);
  void remove_obstacle(geometry::ObstacleId id);
  const geometry::CollisionEnvironment& environment() const { return environment_; }
  /// The null-space posture's angle of joint j [rad], from the next cycle on (the head looking
  /// elsewhere, say). Allocates nothing. Throws std::out_of_range for a joint the model does
  /// not have and std::invalid_argument for an angle outside the joint's software limits.
  void set_posture(int joint, double q);
  double posture(int joint) const { return q_posture_[joint]; }
  /// Forgets the RCA modification.
  void reset_rca() { rca_.reset(); }

  /// Places the base so that the left and right soles are at the given feet poses' midpoint
  /// orientation-free (a first guess), then runs static cycles on `reference` until the task
  /// error is below tol or `max_cycles` passed. Returns the final report.
  CycleReport settle(const TaskReference& reference, int max_cycles = 2000, double tol = 1e-9);

  const RobotState& state() const { return state_; }
  void set_state(const RobotState& state);
  /// Kinematics of the state at the start of the last cycle.
  const KinematicsData& kinematics() const { return kin_; }
  /// The task values (sole poses, CoM, torso orientation) at the start of the last cycle.
  const TaskReference& achieved() const { return achieved_; }
  /// The joint velocities of the last cycle.
  const DofVector& velocity() const { return qdot_; }
  const geometry::CollisionResult& self_collision() const { return collision_result_; }
  const RobotModel& model() const { return model_; }
  const CollisionModel& collision() const { return collision_; }
  int sole_body(int foot) const { return sole_[foot]; }
  int torso_body() const { return torso_; }

 private:
  void measure();

  const RobotModel& model_;
  const CollisionModel& collision_;
  ControllerOptions options_;
  geometry::CollisionEnvironment environment_;
  RobotState state_;
  Eigen::VectorXd q_posture_;
  KinematicsData kin_;
  std::array<int, 2> sole_{};
  int torso_ = -1;

  // Workspace.
  TaskReference achieved_;
  TaskJacobian J_;
  TaskJacobian JWinv_;
  Jacobian6 J_point_a_, J_point_b_;
  Eigen::Matrix<double, kTaskDim, kTaskDim> A_;
  Eigen::LLT<Eigen::Matrix<double, kTaskDim, kTaskDim>> llt_;
  TaskVector wdot_, z_;
  DofVector w_inv_, grad_, qdot_;
  std::vector<Eigen::Isometry3d> X_WS_;
  geometry::CollisionResult collision_result_;
  CycleReport report_;
  Rca rca_;
  TaskReference reference_;
};

}  // namespace hurdle::walking
