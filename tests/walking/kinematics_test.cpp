// Forward kinematics and Jacobians of the Lola model, checked against finite differences of
// the forward kinematics (central differences over every velocity coordinate).

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tests/walking/walk_util.hpp"
#include "walking/kinematics.hpp"

namespace hurdle::walking {
namespace {

// Central finite difference of a body point's position and the body's orientation along
// velocity coordinate k.
struct Fd {
  Eigen::Vector3d linear, angular, com;
};

Fd finite_difference(const RobotModel& model, const RobotState& s0, int body,
                     const Eigen::Vector3d& p_B, int k, double h) {
  KinematicsData data(model);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(model.dof());
  v[k] = 1.0;
  RobotState plus = s0, minus = s0;
  integrate(model, v, h, plus);
  integrate(model, v, -h, minus);
  forward_kinematics(model, plus, data);
  const Eigen::Isometry3d X_plus = data.X_WB[body];
  const Eigen::Vector3d c_plus = data.p_WCm;
  forward_kinematics(model, minus, data);
  const Eigen::Isometry3d X_minus = data.X_WB[body];
  const Eigen::Vector3d c_minus = data.p_WCm;
  return {(X_plus * p_B - X_minus * p_B) / (2 * h),
          rotation_error(X_minus.linear(), X_plus.linear()) / (2 * h),
          (c_plus - c_minus) / (2 * h)};
}

TEST(Kinematics, JacobiansMatchFiniteDifferences) {
  const RobotModel& model = test::lola();
  std::mt19937 rng(11);
  KinematicsData data(model);
  Jacobian6 J(6, model.dof());
  Jacobian3 Jc(3, model.dof());
  double worst = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    const RobotState s = test::random_state(model, rng);
    forward_kinematics(model, s, data);
    com_jacobian(model, data, Jc);
    for (const char* name :
         {"left_sole", "right_toes", "head_camera", "torso", "right_lower_arm"}) {
      const int body = model.body_index(name);
      const Eigen::Vector3d p_B(0.05, -0.02, 0.03);  // a point off the body's origin
      const Eigen::Vector3d p_W = data.X_WB[body] * p_B;
      point_jacobian(model, data, body, p_W, J);
      for (int k = 0; k < model.dof(); ++k) {
        const Fd fd = finite_difference(model, s, body, p_B, k, 1e-6);
        const double e_lin = (J.col(k).head<3>() - fd.linear).norm();
        const double e_ang = (J.col(k).tail<3>() - fd.angular).norm();
        const double e_com = (Jc.col(k) - fd.com).norm();
        worst = std::max({worst, e_lin, e_ang, e_com});
        ASSERT_LT(e_lin, 1e-6) << name << " linear, coordinate " << k;
        ASSERT_LT(e_ang, 1e-6) << name << " angular, coordinate " << k;
        ASSERT_LT(e_com, 1e-6) << "CoM, coordinate " << k;
      }
    }
  }
  RecordProperty("worst_error", std::to_string(worst));
}

TEST(Kinematics, CentreOfMassIsTheMassWeightedMeanOfTheBodies) {
  const RobotModel& model = test::lola();
  std::mt19937 rng(3);
  KinematicsData data(model);
  const RobotState s = test::random_state(model, rng);
  forward_kinematics(model, s, data);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double mass = 0;
  for (int i = 0; i < model.body_count(); ++i) {
    sum += model.body(i).mass * (data.X_WB[i] * model.body(i).p_BCm);
    mass += model.body(i).mass;
  }
  EXPECT_NEAR(mass, model.total_mass(), 1e-12);
  EXPECT_LT((sum / mass - data.p_WCm).norm(), 1e-12);
}

TEST(Kinematics, ZeroPostureStandsUprightWithTheCameraLookingDown) {
  const RobotModel& model = test::lola();
  KinematicsData data(model);
  RobotState s;
  s.q = Eigen::VectorXd::Zero(model.joint_count());
  forward_kinematics(model, s, data);
  const Eigen::Isometry3d& left = data.X_WB[model.body_index("left_sole")];
  const Eigen::Isometry3d& right = data.X_WB[model.body_index("right_sole")];
  EXPECT_NEAR(left.translation().y(), -right.translation().y(), 1e-12);
  EXPECT_GT(left.translation().y(), 0.05);           // left is +y
  EXPECT_NEAR(left.translation().z(), -0.92, 1e-9);  // hip to sole with straight legs
  // Camera optical frame: z forward and 33 degrees down, x to the right (-y of W).
  const Eigen::Matrix3d R = data.X_WB[model.body_index("head_camera")].linear();
  const double pitch = 33.0 * M_PI / 180.0;
  EXPECT_LT((R.col(2) - Eigen::Vector3d(std::cos(pitch), 0, -std::sin(pitch))).norm(), 1e-9);
  EXPECT_LT((R.col(0) - Eigen::Vector3d(0, -1, 0)).norm(), 1e-9);
}

TEST(Kinematics, RejectsWrongStates) {
  const RobotModel& model = test::lola();
  KinematicsData data(model);
  RobotState s;
  s.q = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(forward_kinematics(model, s, data), std::invalid_argument);
  s.q = Eigen::VectorXd::Zero(model.joint_count());
  s.q[4] = std::nan("");
  EXPECT_THROW(forward_kinematics(model, s, data), std::invalid_argument);
}

}  // namespace
}  // namespace hurdle::walking
