#include "walking/rmrc.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "geometry/check.hpp"

namespace hurdle::walking {
namespace {

bool is_arm_or_head(const std::string& joint) {
  return joint.find("shoulder") != std::string::npos || joint.find("elbow") != std::string::npos ||
         joint.rfind("head", 0) == 0;
}

// dH/dd of the self-collision cost; see ControllerOptions (the collision cost with t_c = 0).
double collision_cost_slope(double d, double d_a, double s0) {
  return CollisionCost{d_a, s0, 0.0}.slope(d);
}

}  // namespace

void ControllerOptions::validate() const {
  const char* owner = "ControllerOptions";
  using geometry::check_in_range;
  check_in_range(owner, "dt", dt, 1e-5, 0.1);
  check_in_range(owner, "position_gain", position_gain, 0.0, 0.5 / dt);
  check_in_range(owner, "orientation_gain", orientation_gain, 0.0, 0.5 / dt);
  check_in_range(owner, "base_weight", base_weight, 1e-6, 1e6);
  check_in_range(owner, "arm_weight", arm_weight, 1e-6, 1e6);
  check_in_range(owner, "joint_weight", joint_weight, 1e-6, 1e6);
  check_in_range(owner, "null_space_gain", null_space_gain, 0.0, 1e3);
  check_in_range(owner, "posture_weight", posture_weight, 0.0, 1e6);
  check_in_range(owner, "limit_buffer", limit_buffer, 1e-3, 1.0);
  check_in_range(owner, "limit_weight", limit_weight, 0.0, 1e6);
  check_in_range(owner, "self_activation_distance", self_activation_distance, 1e-3, 1.0);
  check_in_range(owner, "self_cost_scale", self_cost_scale, 0.0, 1e6);
  rca.validate();
}

RmrcController::RmrcController(const RobotModel& model, const CollisionModel& collision,
                               const ControllerOptions& options, const RobotState& initial,
                               const Eigen::VectorXd& q_posture)
    : model_(model),
      collision_(collision),
      options_(options),
      state_(initial),
      q_posture_(q_posture),
      kin_(model),
      rca_(model, collision, options.rca, Eigen::VectorXd::Ones(model.dof())) {
  options_.validate();
  const int n = model.dof();
  if (n > kMaxDof) {
    throw std::invalid_argument("RmrcController: the model has " + std::to_string(n) +
                                " velocity coordinates, at most " + std::to_string(kMaxDof) +
                                " are supported");
  }
  if (q_posture.size() != model.joint_count() || !q_posture.allFinite()) {
    throw std::invalid_argument("RmrcController: expected a finite posture of " +
                                std::to_string(model.joint_count()) + " joint angles, got " +
                                std::to_string(q_posture.size()));
  }
  // The null-space step is an explicit gradient step of size dt * gain * curvature per cycle
  // (W^-1 <= 1 scales it down further): above 1 it overshoots every cycle.
  double min_range = std::numeric_limits<double>::infinity();
  for (const Joint& j : model.joints())
    min_range = std::min(min_range, j.soft_upper - j.soft_lower);
  const double curvature = options_.posture_weight / (min_range * min_range) +
                           options_.limit_weight / (options_.limit_buffer * options_.limit_buffer);
  const double step_gain =
      options_.null_space_gain * options_.dt * curvature /
      std::min({options_.base_weight, options_.arm_weight, options_.joint_weight, 1.0});
  if (!(step_gain < 1.0)) {
    throw std::invalid_argument(
        "ControllerOptions: null_space_gain * dt * (posture_weight / range^2 + limit_weight / "
        "limit_buffer^2) must be below 1 for a stable null-space motion, got " +
        std::to_string(step_gain));
  }
  sole_ = {model.body_index("left_sole"), model.body_index("right_sole")};
  torso_ = model.body_index("torso");
  geometry::CollisionEnvironment::Options env_options;
  env_options.self_activation_distance =
      std::max(options_.self_activation_distance, options_.rca.self.activation_distance);
  env_options.obstacle_activation_distance = options_.rca.obstacle.activation_distance;
  environment_ = collision.make_environment(env_options);

  J_.setZero(kTaskDim, n);
  JWinv_.setZero(kTaskDim, n);
  J_point_a_.setZero(6, n);
  J_point_b_.setZero(6, n);
  w_inv_.setConstant(n, 1.0 / options_.base_weight);
  for (int j = 0; j < model.joint_count(); ++j) {
    w_inv_[6 + j] =
        1.0 / (is_arm_or_head(model.joint(j).name) ? options_.arm_weight : options_.joint_weight);
  }
  grad_.setZero(n);
  qdot_.setZero(n);
  X_WS_.assign(collision.segments.size(), Eigen::Isometry3d::Identity());
  rca_ = Rca(model, collision, options_.rca, Eigen::VectorXd(w_inv_));
  set_state(initial);
}

void RmrcController::set_state(const RobotState& state) {
  if (state.q.size() != model_.joint_count()) {
    throw std::invalid_argument("RmrcController: expected " + std::to_string(model_.joint_count()) +
                                " joint angles, got " + std::to_string(state.q.size()));
  }
  state_ = state;
  measure();
}

void RmrcController::set_posture(int joint, double q) {
  if (joint < 0 || joint >= model_.joint_count()) {
    throw std::out_of_range("RmrcController::set_posture: joint " + std::to_string(joint) + " of " +
                            std::to_string(model_.joint_count()));
  }
  const Joint& j = model_.joint(joint);
  if (!(q >= j.soft_lower && q <= j.soft_upper)) {
    std::ostringstream m;
    m << "RmrcController::set_posture: " << j.name << " must be within its software limits ["
      << j.soft_lower << ", " << j.soft_upper << "] rad, got " << q;
    throw std::invalid_argument(m.str());
  }
  q_posture_[joint] = q;
}

void RmrcController::measure() {
  forward_kinematics(model_, state_, kin_);
  for (int f = 0; f < 2; ++f) achieved_.X_WF[f] = kin_.X_WB[sole_[f]];
  achieved_.p_WCm = kin_.p_WCm;
  achieved_.R_WT = kin_.X_WB[torso_].linear();
  for (std::size_t s = 0; s < X_WS_.size(); ++s) X_WS_[s] = kin_.X_WB[collision_.segments[s].body];
  environment_.evaluate(X_WS_, collision_result_);
}

void RmrcController::add_obstacle(geometry::ObstacleId id, std::vector<geometry::Ssv> ssvs_W) {
  environment_.add_obstacle(id, std::move(ssvs_W));
  measure();
}
void RmrcController::update_obstacle(geometry::ObstacleId id, std::vector<geometry::Ssv> ssvs_W) {
  environment_.update_obstacle(id, std::move(ssvs_W));
  measure();
}
void RmrcController::remove_obstacle(geometry::ObstacleId id) {
  environment_.remove_obstacle(id);
  measure();
}

const CycleReport& RmrcController::step(const TaskReference& ref) { return step(ref, {}); }

const CycleReport& RmrcController::step(const TaskReference& ideal, const SwingContext& swing) {
  reference_ = ideal;
  RcaReport rca_report;
  rca_.apply(kin_, collision_result_, state_.q, swing, options_.dt, reference_, rca_report);
  const TaskReference& ref = reference_;
  const double kp = options_.position_gain, ko = options_.orientation_gain;
  CycleReport& r = report_;
  r = CycleReport{};
  r.rca = rca_report;

  // Task velocity with the closed-loop correction of the current error.
  for (int f = 0; f < 2; ++f) {
    const Eigen::Vector3d e_p = ref.X_WF[f].translation() - achieved_.X_WF[f].translation();
    const Eigen::Vector3d e_o = rotation_error(achieved_.X_WF[f].linear(), ref.X_WF[f].linear());
    wdot_.segment<3>(6 * f) = ref.v_WF[f] + kp * e_p;
    wdot_.segment<3>(6 * f + 3) = ref.w_WF[f] + ko * e_o;
    r.position_error = std::max(r.position_error, e_p.norm());
    r.orientation_error = std::max(r.orientation_error, e_o.norm());
    frame_jacobian(model_, kin_, sole_[f], J_.middleRows<6>(6 * f));
  }
  const Eigen::Vector3d e_c = ref.p_WCm - achieved_.p_WCm;
  const Eigen::Vector3d e_t = rotation_error(achieved_.R_WT, ref.R_WT);
  wdot_.segment<3>(12) = ref.v_WCm + kp * e_c;
  wdot_.segment<3>(15) = ref.w_WT + ko * e_t;
  r.position_error = std::max(r.position_error, e_c.norm());
  r.orientation_error = std::max(r.orientation_error, e_t.norm());
  com_jacobian(model_, kin_, J_.middleRows<3>(12));
  frame_jacobian(model_, kin_, torso_, J_point_a_);
  J_.middleRows<3>(15) = J_point_a_.bottomRows<3>();

  // Gradient of H over the velocity coordinates: posture and joint limits...
  grad_.setZero();
  r.min_limit_margin = std::numeric_limits<double>::infinity();
  for (int j = 0; j < model_.joint_count(); ++j) {
    const Joint& joint = model_.joint(j);
    const double q = state_.q[j];
    const double range = joint.soft_upper - joint.soft_lower;
    double g = options_.posture_weight * (q - q_posture_[j]) / (range * range);
    const double b = options_.limit_buffer;
    const double over_upper = q - (joint.soft_upper - b), over_lower = (joint.soft_lower + b) - q;
    if (over_upper > 0.0) g += options_.limit_weight * over_upper / (b * b);
    if (over_lower > 0.0) g -= options_.limit_weight * over_lower / (b * b);
    grad_[6 + j] = g;
    const double margin = std::min(joint.soft_upper - q, q - joint.soft_lower);
    if (margin < r.min_limit_margin) {
      r.min_limit_margin = margin;
      r.min_limit_joint = j;
    }
  }
  // ...and self collision: dd/dv = n_BA^T (J_A(p_A) - J_B(p_B)).
  r.min_self_distance = std::numeric_limits<double>::infinity();
  for (const geometry::PairDistance& pair : collision_result_.self_pairs) {
    const double d = pair.closest.distance;
    r.min_self_distance = std::min(r.min_self_distance, d);
    const double slope =
        collision_cost_slope(d, options_.self_activation_distance, options_.self_cost_scale);
    if (!pair.evaluated || slope == 0.0) continue;
    ++r.active_self_pairs;
    point_jacobian(model_, kin_, collision_.segments[pair.segment].body, pair.closest.p_core_A,
                   J_point_a_);
    point_jacobian(model_, kin_, collision_.segments[pair.other].body, pair.closest.p_core_B,
                   J_point_b_);
    grad_.noalias() += (slope * J_point_a_.topRows<3>().transpose()) * pair.closest.n_BA;
    grad_.noalias() -= (slope * J_point_b_.topRows<3>().transpose()) * pair.closest.n_BA;
  }
  grad_ *= options_.null_space_gain;  // y

  // qdot = J# (wdot + J y) - y with J# = W^-1 J^T (J W^-1 J^T)^-1.
  JWinv_.noalias() = J_ * w_inv_.asDiagonal();
  A_.noalias() = JWinv_ * J_.transpose();
  llt_.compute(A_);
  z_.noalias() = J_ * grad_;
  z_ += wdot_;
  if (llt_.info() != Eigen::Success || !z_.allFinite()) {
    r.ok = false;
  } else {
    llt_.solveInPlace(z_);
    qdot_.noalias() = JWinv_.transpose() * z_;
    qdot_ -= grad_;
    r.ok = qdot_.allFinite();
  }
  if (!r.ok) qdot_.setZero();  // safe stop: hold the posture

  integrate(model_, qdot_, options_.dt, state_);
  measure();
  return r;
}

CycleReport RmrcController::settle(const TaskReference& reference, int max_cycles, double tol) {
  TaskReference still = reference;
  for (int f = 0; f < 2; ++f) still.v_WF[f].setZero(), still.w_WF[f].setZero();
  still.v_WCm.setZero();
  still.w_WT.setZero();
  // First guess: translate the robot so that its soles' midpoint meets the reference's.
  const Eigen::Vector3d offset =
      0.5 * (reference.X_WF[0].translation() + reference.X_WF[1].translation()) -
      0.5 * (achieved_.X_WF[0].translation() + achieved_.X_WF[1].translation());
  RobotState s = state_;
  s.X_WB.translation() += offset;
  set_state(s);
  CycleReport last;
  for (int i = 0; i < max_cycles; ++i) {
    last = step(still);
    if (!last.ok || (last.position_error < tol && last.orientation_error < tol)) break;
  }
  qdot_.setZero();
  return last;
}

}  // namespace hurdle::walking
