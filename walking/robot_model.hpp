#pragma once

/// @file
/// The constant kinematic model of the robot: a floating base plus a tree of revolute joints,
/// read from a URDF file (urdfdom), with masses, centres of mass and joint limits.
///
/// Velocity coordinates (the columns of every Jacobian), n = 6 + joints:
///   v = [v_WB (3, base origin velocity in W), w_WB (3, base angular velocity in W), qdot (joints)]
/// Joints are ordered as the list given to the loader (by default kLolaJoints), not as in the file.

#include <array>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

namespace hurdle::walking {

/// Lola's 24 joints in the order of q: pelvis 2, left leg 7, right leg 7, left arm 3,
/// right arm 3, head 2.
// clang-format off
inline constexpr std::array<std::string_view, 24> kLolaJoints = {
    "pelvis_rotation", "pelvis_adduction",
    "left_hip_rotation", "left_hip_adduction", "left_hip_flexion", "left_knee",
    "left_ankle_flexion", "left_ankle_adduction", "left_toe",
    "right_hip_rotation", "right_hip_adduction", "right_hip_flexion", "right_knee",
    "right_ankle_flexion", "right_ankle_adduction", "right_toe",
    "left_shoulder_flexion", "left_shoulder_adduction", "left_elbow",
    "right_shoulder_flexion", "right_shoulder_adduction", "right_elbow",
    "head_pan", "head_tilt"};
// clang-format on

/// Software joint limits lie this far [rad] inside the hardware limits (5 degrees).
inline constexpr double kSoftwareLimitInset = 5.0 * 3.14159265358979323846 / 180.0;

/// A rigid body of the tree. Its frame B is the frame of the joint that carries it.
struct Body {
  std::string name;
  int parent = -1;  ///< index of the parent body; -1 for the root (the floating base)
  /// The joint frame J in the parent's frame P at zero joint angle (URDF joint origin); B = J
  /// rotated about the axis by the joint angle.
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();
  int joint = -1;  ///< index into q of the revolute joint carrying the body; -1 when fixed
  Eigen::Vector3d axis_B = Eigen::Vector3d::UnitZ();  ///< unit joint axis in B
  double mass = 0.0;                                  ///< [kg]
  Eigen::Vector3d p_BCm = Eigen::Vector3d::Zero();    ///< centre of mass in B [m]
};

/// A revolute joint with its limits [rad].
struct Joint {
  std::string name;
  int body = -1;                              ///< the body it carries
  double lower = 0.0, upper = 0.0;            ///< hardware limits
  double soft_lower = 0.0, soft_upper = 0.0;  ///< software limits, kSoftwareLimitInset inside
};

/// The constant model. Bodies are ordered parent before child (body 0 is the root).
class RobotModel {
 public:
  /// Reads a URDF file. Throws std::runtime_error naming the file and what is wrong when it
  /// cannot be read or parsed, when a joint of `joint_order` is missing, is not revolute or has
  /// no usable limits, when the file has further movable joints, or a mass is negative.
  static RobotModel from_urdf_file(const std::string& path,
                                   std::span<const std::string_view> joint_order = kLolaJoints);
  /// As from_urdf_file(), from the XML text; `source` names it in messages.
  static RobotModel from_urdf_string(const std::string& xml, const std::string& source,
                                     std::span<const std::string_view> joint_order = kLolaJoints);

  const std::string& name() const { return name_; }
  int body_count() const { return static_cast<int>(bodies_.size()); }
  int joint_count() const { return static_cast<int>(joints_.size()); }
  /// Number of velocity coordinates: 6 (floating base) + joint_count().
  int dof() const { return 6 + joint_count(); }
  const Body& body(int i) const { return bodies_.at(i); }
  const Joint& joint(int j) const { return joints_.at(j); }
  std::span<const Body> bodies() const { return bodies_; }
  std::span<const Joint> joints() const { return joints_; }
  /// Index of the named body or joint; throws std::out_of_range naming it.
  int body_index(std::string_view name) const;
  int joint_index(std::string_view name) const;
  double total_mass() const { return total_mass_; }
  /// The joints (indices into q) on the path from the root to `body`, root first.
  std::span<const int> path_joints(int body) const;
  /// True if `ancestor` is `body` or lies on its path to the root.
  bool is_ancestor(int ancestor, int body) const;

 private:
  std::string name_;
  std::vector<Body> bodies_;
  std::vector<Joint> joints_;
  std::vector<std::vector<int>> path_joints_;
  double total_mass_ = 0.0;
};

/// The directory holding lola.urdf and lola_collision.json in the source tree.
std::string default_model_dir();

}  // namespace hurdle::walking
