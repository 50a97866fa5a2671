#pragma once

/// @file
/// Forward kinematics, frame Jacobians, the centre of mass and its Jacobian, for a constant
/// RobotModel and a preallocated KinematicsData workspace (Pinocchio style: the functions write
/// into the workspace and allocate nothing once it is built).

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "walking/robot_model.hpp"

namespace hurdle::walking {

/// The robot's configuration: floating-base pose and joint angles.
struct RobotState {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  ///< the root body (pelvis) in W
  Eigen::VectorXd q;                                       ///< joint angles [rad], model order
};

/// Jacobians map velocity coordinates v = [v_WB, w_WB, qdot] (see robot_model.hpp) to
/// [linear; angular] velocities in W.
using Jacobian6 = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Jacobian3 = Eigen::Matrix<double, 3, Eigen::Dynamic>;

/// Workspace of the kinematics functions, sized for one model.
struct KinematicsData {
  explicit KinematicsData(const RobotModel& model);

  std::vector<Eigen::Isometry3d> X_WB;  ///< every body's pose in W (after forward_kinematics)
  Eigen::Vector3d p_WCm = Eigen::Vector3d::Zero();  ///< whole-robot centre of mass in W
  // Per body: mass of the subtree rooted at it and the mass-weighted sum of its CoMs in W.
  std::vector<double> subtree_mass;
  std::vector<Eigen::Vector3d> subtree_moment;
};

/// Poses of all bodies and the centre of mass for `state`. Throws std::invalid_argument if
/// state.q has the wrong size or anything is non-finite.
void forward_kinematics(const RobotModel& model, const RobotState& state, KinematicsData& data);

/// Jacobian (6 x dof) of the frame attached to `body` whose origin is at p_W: rows 0-2 its
/// origin's linear velocity, rows 3-5 its angular velocity, both in W. Needs forward_kinematics.
void point_jacobian(const RobotModel& model, const KinematicsData& data, int body,
                    const Eigen::Vector3d& p_W, Eigen::Ref<Jacobian6> J);

/// point_jacobian() at the body's own origin.
void frame_jacobian(const RobotModel& model, const KinematicsData& data, int body,
                    Eigen::Ref<Jacobian6> J);

/// Jacobian (3 x dof) of the whole-robot centre of mass. Needs forward_kinematics.
void com_jacobian(const RobotModel& model, const KinematicsData& data, Eigen::Ref<Jacobian3> J);

/// Integrates the velocity v (size dof) over dt: base position and orientation (exponential
/// map of w_WB dt, applied in W) and joint angles.
void integrate(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& v, double dt,
               RobotState& state);

/// Rotation vector (axis times angle, in W) that takes R_WA onto R_WB: log(R_WB R_WA^T).
Eigen::Vector3d rotation_error(const Eigen::Matrix3d& R_WA, const Eigen::Matrix3d& R_WB);

/// R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy);

}  // namespace hurdle::walking
