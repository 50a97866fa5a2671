#include "walking/kinematics.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace hurdle::walking {
namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d S;
  S << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return S;
}

}  // namespace

KinematicsData::KinematicsData(const RobotModel& model)
    : X_WB(model.body_count(), Eigen::Isometry3d::Identity()),
      subtree_mass(model.body_count(), 0.0),
      subtree_moment(model.body_count(), Eigen::Vector3d::Zero()) {}

void forward_kinematics(const RobotModel& model, const RobotState& state, KinematicsData& data) {
  if (state.q.size() != model.joint_count()) {
    throw std::invalid_argument("forward_kinematics: expected " +
                                std::to_string(model.joint_count()) + " joint angles, got " +
                                std::to_string(state.q.size()));
  }
  if (!state.q.allFinite() || !state.X_WB.matrix().allFinite()) {
    throw std::invalid_argument("forward_kinematics: the state has non-finite values");
  }
  const auto bodies = model.bodies();
  const int n = model.body_count();
  for (int i = 0; i < n; ++i) {
    const Body& b = bodies[i];
    Eigen::Isometry3d& X = data.X_WB[i];
    X = b.parent < 0 ? state.X_WB : data.X_WB[b.parent] * b.X_PJ;
    if (b.joint >= 0) X.linear() = X.linear() * Eigen::AngleAxisd(state.q[b.joint], b.axis_B);
    data.subtree_mass[i] = b.mass;
    data.subtree_moment[i] = b.mass * (X * b.p_BCm);
  }
  // Children follow their parents, so one reverse pass accumulates every subtree.
  for (int i = n - 1; i > 0; --i) {
    const int p = bodies[i].parent;
    data.subtree_mass[p] += data.subtree_mass[i];
    data.subtree_moment[p] += data.subtree_moment[i];
  }
  data.p_WCm = data.subtree_moment[0] / data.subtree_mass[0];
}

void point_jacobian(const RobotModel& model, const KinematicsData& data, int body,
                    const Eigen::Vector3d& p_W, Eigen::Ref<Jacobian6> J) {
  J.setZero();
  const Eigen::Vector3d r = p_W - data.X_WB[0].translation();
  J.block<3, 3>(0, 0).setIdentity();
  J.block<3, 3>(0, 3) = -skew(r);
  J.block<3, 3>(3, 3).setIdentity();
  for (const int j : model.path_joints(body)) {
    const int b = model.joint(j).body;
    const Eigen::Isometry3d& X = data.X_WB[b];
    const Eigen::Vector3d a_W = X.linear() * model.body(b).axis_B;
    J.block<3, 1>(0, 6 + j) = a_W.cross(p_W - X.translation());
    J.block<3, 1>(3, 6 + j) = a_W;
  }
}

void frame_jacobian(const RobotModel& model, const KinematicsData& data, int body,
                    Eigen::Ref<Jacobian6> J) {
  point_jacobian(model, data, body, data.X_WB[body].translation(), J);
}

void com_jacobian(const RobotModel& model, const KinematicsData& data, Eigen::Ref<Jacobian3> J) {
  const double M = data.subtree_mass[0];
  J.block<3, 3>(0, 0).setIdentity();
  J.block<3, 3>(0, 3) = -skew(data.p_WCm - data.X_WB[0].translation());
  // A joint moves its subtree: d(M c)/dq_j = a x (sum m_i c_i - m_sub p_J).
  for (int j = 0; j < model.joint_count(); ++j) {
    const int b = model.joint(j).body;
    const Eigen::Isometry3d& X = data.X_WB[b];
    const Eigen::Vector3d a_W = X.linear() * model.body(b).axis_B;
    J.col(6 + j) = a_W.cross(data.subtree_moment[b] - data.subtree_mass[b] * X.translation()) / M;
  }
}

void integrate(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& v, double dt,
               RobotState& state) {
  state.X_WB.translation() += dt * v.head<3>();
  const Eigen::Vector3d w = dt * v.segment<3>(3);
  const double angle = w.norm();
  if (angle > 0.0) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
    // Re-orthonormalise through a quaternion so that rounding does not accumulate.
    state.X_WB.linear() =
        Eigen::Quaterniond(R * state.X_WB.linear()).normalized().toRotationMatrix();
  }
  state.q += dt * v.tail(model.joint_count());
}

Eigen::Vector3d rotation_error(const Eigen::Matrix3d& R_WA, const Eigen::Matrix3d& R_WB) {
  const Eigen::AngleAxisd aa(R_WB * R_WA.transpose());
  return aa.angle() * aa.axis();
}

Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace hurdle::walking
