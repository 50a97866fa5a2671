#pragma once

// Shared set-up of the walking tests: the Lola model files from the source tree and a seeded
// random configuration within the joint limits.

#include <random>
#include <string>

#include "walking/collision_model.hpp"
#include "walking/kinematics.hpp"
#include "walking/robot_model.hpp"

namespace hurdle::walking::test {

inline const RobotModel& lola() {
  static const RobotModel model = RobotModel::from_urdf_file(default_model_dir() + "/lola.urdf");
  return model;
}

inline const CollisionModel& lola_collision() {
  static const CollisionModel model =
      CollisionModel::from_json_file(default_model_dir() + "/lola_collision.json", lola());
  return model;
}

inline RobotState random_state(const RobotModel& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  RobotState s;
  s.q.resize(model.joint_count());
  for (int j = 0; j < model.joint_count(); ++j) {
    const Joint& joint = model.joint(j);
    s.q[j] = joint.soft_lower + u(rng) * (joint.soft_upper - joint.soft_lower);
  }
  const Eigen::Vector3d axis = Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
  s.X_WB.linear() = Eigen::AngleAxisd(2.0 * u(rng), axis.normalized()).toRotationMatrix();
  s.X_WB.translation() = Eigen::Vector3d(u(rng), u(rng), 1.0 + u(rng));
  return s;
}

}  // namespace hurdle::walking::test
