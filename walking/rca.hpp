#pragma once

/// @file
/// Reactive 3D collision avoidance (RCA, the paper, section III-C, equations 9-15): every control
/// cycle, the gradient of H = H_coll + H_limit + H_att is projected into the swing foot's six task
/// coordinates only,
///   xdot_F = S wdot_0 - (S J)^#T grad H,
/// which turns the ideal reference w0 into the modified reference w1 that the controller tracks.
/// H_coll: the SSV distances of the swing leg's segments to every obstacle near the robot and to
/// the stance leg (own activation distances); H_limit: the joint limits of the chain from the
/// stance foot to the swing foot; H_att = 0.5 k |e_F|^2 with e_F = w1_F - w0_F. The gradient is
/// low-pass filtered (SSV distance gradients can jump). Towards touch-down the error is planned
/// back to zero with an overshoot-free quintic (equation 14), so the foot lands on the planned
/// foothold. Derivation and parameters: walking/RCA.md. Allocation-free per cycle.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "geometry/collision_environment.hpp"
#include "walking/collision_cost.hpp"
#include "walking/collision_model.hpp"
#include "walking/kinematics.hpp"
#include "walking/robot_model.hpp"

namespace hurdle::walking {

struct TaskReference;
using Vector6d = Eigen::Matrix<double, 6, 1>;

struct RcaOptions {
  bool enabled = false;
  /// Obstacle pairs: the cost's slope at contact is the speed [m/s] with which the foot is
  /// pushed away at d = 0 (the projection maps the gradient into task velocities).
  CollisionCost obstacle{0.08, 1.5, 0.5};
  /// Swing leg against stance leg, active in single support only. The activation distance stays
  /// below the soles' gap at lift-off and touch-down (1 cm for feet 0.18 m apart), or the cost
  /// would push every swing foot sideways.
  CollisionCost self{0.008, 0.3, 0.0};
  /// H_limit: quadratic in how far a joint of the chain is inside the last `limit_buffer` [rad]
  /// before its software limit; `limit_weight` [m/s per rad] scales its task-space push.
  double limit_buffer = 0.10, limit_weight = 0.5;
  /// Past a joint's software limit, towards its hardware limit (kSoftwareLimitInset further), a
  /// second quadratic with this weight [m/s per rad]: it keeps RCA's modification from driving
  /// a joint into its hardware limit, where the controller stops. The paper asks for weights
  /// that keep both collisions and joint limits away. Measured on `hurdle eval --count 1000`
  /// (SSTA + RCA; walks stopped at a hardware limit / collided): 0 (no such part) 12 / 1,
  /// 2: 5 / 2, 5: 4 / 2 (the 4 at the pelvis, outside the chain; the new collision a knee held
  /// short of straight while its foot steps over a box), 20: 4 / 3. The same weight in the
  /// buffer before the software limit (limit_weight 5): 2 / 18.
  double hard_limit_weight = 5.0;
  double attractor_gain = 2.0;  ///< k of H_att [1/s]
  double filter_time = 0.02;    ///< time constant of the gradient's low-pass filter [s]
  double max_speed = 1.0;       ///< of the modification e_F, per coordinate [m/s, rad/s]
  double max_acceleration = 10.0;  ///< of e_F, per coordinate [m/s^2, rad/s^2]
  /// From this fraction of the swing on, e_F follows the quintic back to zero at touch-down.
  double return_fraction = 0.8;
  /// Weight of the orientation coordinates in the projection (1: as the controller's).
  double rotation_scale = 0.3;
  /// The sole rectangle (for the floor: no corner of the modified sole goes below it) [m].
  double foot_length = 0.22, foot_width = 0.14;
  /// [m] the modified sole's lowest corner stays this high above the floor, or as high as the
  /// ideal sole's where that is lower (lift-off, touch-down; while returning, the floor): the
  /// achieved foot lags the modified reference by up to about 1.5 mm when RCA pushes it down
  /// (measured on the random suite: a rolled swing sole's edge 1.5 mm under the floor without).
  double floor_margin = 0.005;
  /// The swing leg's reach: the modification does not move the swing ankle farther from its
  /// hip than this fraction of the leg's length (hip to knee to ankle, stretched), or than the
  /// ideal reference does where that is farther. A trailing foot lifting off behind a long step
  /// is near full stretch; RCA pushing it back from an obstacle in front of its toe straightened
  /// the knee, and at that singularity the pelvis joints ran into their hardware limits within
  /// 40 ms (perception suite seed 16). 0: off.
  double max_reach = 0.98;
  void validate() const;  ///< throws std::invalid_argument naming the field
};

/// Where the walk is: which foot swings and how far along.
struct SwingContext {
  int foot = -1;           ///< swinging foot (Side index), -1 in double support
  double phase = 0.0;      ///< of the single support, [0, 1]
  double time_left = 0.0;  ///< until touch-down [s]
};

/// What one RCA cycle did.
struct RcaReport {
  bool active = false;                     ///< a swing was modified this cycle
  double min_obstacle_distance = 1e9;      ///< least evaluated obstacle pair distance [m]
  double min_swing_obstacle_distance = 1e9;  ///< of the swing leg's pairs [m]
  int active_pairs = 0;                    ///< pairs within their activation distance
  Vector6d error = Vector6d::Zero();       ///< e_F after this cycle
  bool returning = false;                  ///< e_F follows the return quintic
  int floor_clamps = 0;                    ///< e_F was raised to keep the sole above the floor
  int reach_clamps = 0;  ///< e_F was taken back to keep the swing ankle within the leg's reach
};

class Rca {
 public:
  /// `w_inv`: the controller's inverse weights W^-1 over the velocity coordinates.
  Rca(const RobotModel& model, const CollisionModel& collision, const RcaOptions& options,
      const Eigen::VectorXd& w_inv);

  const RcaOptions& options() const { return options_; }
  /// Forgets the modification (a new walk).
  void reset();

  /// One cycle: reads the obstacle and self pairs evaluated for the current state, updates e_F and
  /// writes w1 over the swing foot's part of `reference` (w0 on entry). dt [s].
  void apply(const KinematicsData& kin, const geometry::CollisionResult& collision,
             const Eigen::VectorXd& q, const SwingContext& swing, double dt,
             TaskReference& reference, RcaReport& report);

  /// The joint-space gradient of H_coll + H_limit of the last cycle (velocity coordinates).
  const Eigen::VectorXd& joint_gradient() const { return grad_q_; }
  /// Its projection into the swing foot's task space, before filtering.
  const Vector6d& task_gradient() const { return grad_x_; }
  /// H_coll + H_limit of the last cycle.
  double cost() const { return cost_; }

  /// H_coll + H_limit and its joint-space gradient for a state (for tests: the gradient against
  /// finite differences). `kin` and `collision` must belong to the same state.
  double evaluate_cost(const KinematicsData& kin, const geometry::CollisionResult& collision,
                       int swing_foot, const Eigen::VectorXd& q, Eigen::VectorXd* gradient);

 private:
  double accumulate(const KinematicsData& kin, const geometry::CollisionResult& collision,
                    int swing_foot, const Eigen::VectorXd& q, RcaReport* report);

  const RobotModel* model_;
  const CollisionModel* collision_;
  RcaOptions options_;
  Eigen::VectorXd w_inv_;
  std::array<std::vector<char>, 2> leg_segment_;  // per side: segment is on that leg
  std::array<std::vector<int>, 2> leg_joints_;    // per side: the leg's joint indices
  std::array<int, 2> sole_{};
  std::array<int, 2> hip_{}, ankle_{};  // per side: the thigh's and the ankle's bodies
  std::array<double, 2> leg_length_{};  // [m] hip to ankle, stretched
  double half_length_ = 0.11, half_width_ = 0.07;

  // State.
  int foot_ = -1;
  Vector6d e_ = Vector6d::Zero(), de_ = Vector6d::Zero(), filtered_ = Vector6d::Zero();
  bool returning_ = false;
  double last_clearance_ = 0.0;  // of the modified sole's lowest corner above the floor
  Vector6d return_e0_ = Vector6d::Zero(), return_v0_ = Vector6d::Zero();
  double return_t_ = 0.0, return_T_ = 0.0;

  // Workspace.
  Eigen::VectorXd grad_q_, wg_;
  Jacobian6 J_F_, J_p_, JW_;
  std::vector<Eigen::Vector3d> force_, moment_;  // per segment: summed pushes about its origin
  Eigen::Matrix<double, 6, 6> A_;
  Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt_;
  Vector6d grad_x_ = Vector6d::Zero();
  double cost_ = 0.0;
};

}  // namespace hurdle::walking
