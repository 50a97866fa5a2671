#include "walking/rca.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

#include "geometry/check.hpp"
#include "walking/rmrc.hpp"

namespace hurdle::walking {

namespace {

constexpr double kFloorBand = 0.02;  // [m]

bool starts_with(const std::string& s, const std::string& prefix) {
  return s.rfind(prefix, 0) == 0;
}

// Hermite quintic from (e0, slope V = v0 T, curvature 0) at u = 0 to rest at zero at u = 1.
double return_value(double e0, double V, double u) {
  const double u3 = u * u * u;
  return e0 * (1.0 - u3 * (10.0 - 15.0 * u + 6.0 * u * u)) + V * (u - u3 * (6.0 - 8.0 * u + 3.0 * u * u));
}
double return_slope(double e0, double V, double u) {
  const double u2 = u * u;
  return e0 * (-30.0 * u2 * (1.0 - 2.0 * u + u2)) + V * (1.0 - u2 * (18.0 - 32.0 * u + 15.0 * u2));
}

}  // namespace

void RcaOptions::validate() const {
  using geometry::check_in_range;
  const char* o = "RcaOptions";
  obstacle.validate("RcaOptions.obstacle");
  self.validate("RcaOptions.self");
  check_in_range(o, "limit_buffer [rad]", limit_buffer, 1e-3, 1.0);
  check_in_range(o, "limit_weight", limit_weight, 0.0, 1e3);
  check_in_range(o, "hard_limit_weight", hard_limit_weight, 0.0, 1e3);
  check_in_range(o, "attractor_gain [1/s]", attractor_gain, 0.0, 1e3);
  check_in_range(o, "filter_time [s]", filter_time, 0.0, 1.0);
  check_in_range(o, "max_speed", max_speed, 1e-3, 100.0);
  check_in_range(o, "max_acceleration", max_acceleration, 1e-3, 1e4);
  check_in_range(o, "return_fraction", return_fraction, 0.05, 0.99);
  check_in_range(o, "rotation_scale", rotation_scale, 0.0, 10.0);
  check_in_range(o, "foot_length [m]", foot_length, 0.01, 1.0);
  check_in_range(o, "floor_margin [m]", floor_margin, 0.0, 0.1);
  check_in_range(o, "foot_width [m]", foot_width, 0.01, 1.0);
  check_in_range(o, "max_reach", max_reach, 0.0, 1.0);
}

Rca::Rca(const RobotModel& model, const CollisionModel& collision, const RcaOptions& options,
         const Eigen::VectorXd& w_inv)
    : model_(&model), collision_(&collision), options_(options), w_inv_(w_inv) {
  options_.validate();
  if (w_inv.size() != model.dof()) {
    throw std::invalid_argument("Rca: expected " + std::to_string(model.dof()) +
                                " inverse weights, got " + std::to_string(w_inv.size()));
  }
  const char* sides[] = {"left_", "right_"};
  for (int f = 0; f < 2; ++f) {
    leg_segment_[f].assign(collision.segments.size(), 0);
    for (std::size_t s = 0; s < collision.segments.size(); ++s) {
      const std::string& b = collision.segments[s].body_name;
      const bool leg = b.find("thigh") != std::string::npos ||
                       b.find("shank") != std::string::npos ||
                       b.find("foot") != std::string::npos || b.find("toe") != std::string::npos;
      leg_segment_[f][s] = starts_with(b, sides[f]) && leg;
    }
    for (int j = 0; j < model.joint_count(); ++j) {
      const std::string& n = model.joint(j).name;
      if (!starts_with(n, sides[f])) continue;
      if (n.find("hip") != std::string::npos || n.find("knee") != std::string::npos ||
          n.find("ankle") != std::string::npos || n.find("toe") != std::string::npos) {
        leg_joints_[f].push_back(j);
      }
    }
  }
  sole_ = {model.body_index("left_sole"), model.body_index("right_sole")};
  // The leg's length from the joint origins of the nominal (zero) posture: the thigh's origin
  // is the hip, the ankle link's the ankle, with the knee between.
  {
    RobotState zero;
    zero.q = Eigen::VectorXd::Zero(model.joint_count());
    KinematicsData k(model);
    forward_kinematics(model, zero, k);
    for (int f = 0; f < 2; ++f) {
      const std::string side = sides[f];
      hip_[f] = model.body_index(side + "thigh");
      ankle_[f] = model.body_index(side + "ankle_link");
      const int shank = model.body_index(side + "shank");
      leg_length_[f] = (k.X_WB[shank].translation() - k.X_WB[hip_[f]].translation()).norm() +
                       (k.X_WB[ankle_[f]].translation() - k.X_WB[shank].translation()).norm();
    }
  }
  half_length_ = 0.5 * options_.foot_length;
  half_width_ = 0.5 * options_.foot_width;
  grad_q_.setZero(model.dof());
  wg_.setZero(model.dof());
  J_F_.setZero(6, model.dof());
  J_p_.setZero(6, model.dof());
  JW_.setZero(6, model.dof());
  // Eigen's LLT leaves its status uninitialised until compute(): factor once so that copies of
  // this object (the controller assigns one) read a valid value.
  llt_.compute(Eigen::Matrix<double, 6, 6>::Identity());
  force_.assign(collision.segments.size(), Eigen::Vector3d::Zero());
  moment_.assign(collision.segments.size(), Eigen::Vector3d::Zero());
}

void Rca::reset() {
  foot_ = -1;
  e_.setZero();
  de_.setZero();
  filtered_.setZero();
  returning_ = false;
  last_clearance_ = 0.0;
}

double Rca::accumulate(const KinematicsData& kin, const geometry::CollisionResult& collision,
                       int swing, const Eigen::VectorXd& q, RcaReport* report) {
  grad_q_.setZero();
  double cost = 0.0;
  const int stance = 1 - swing;
  // Obstacle pairs of the swing leg: dd/dv = n_BA^T J_A(p_A) (obstacles do not move with q).
  // Each pair's push f = H'(d) n_BA at p_A is summed per segment as a force and a moment about
  // the segment's origin o: f^T J(p) = F^T J_lin(o) + M^T J_ang(o), F = sum f, M = sum (p - o) x f,
  // so one frame Jacobian per segment replaces one point Jacobian per pair.
  for (std::size_t s = 0; s < force_.size(); ++s) force_[s].setZero(), moment_[s].setZero();
  const auto push = [&](int segment, const Eigen::Vector3d& p, const Eigen::Vector3d& f) {
    const Eigen::Vector3d o = kin.X_WB[collision_->segments[segment].body].translation();
    force_[segment] += f;
    moment_[segment] += (p - o).cross(f);
  };
  for (const geometry::PairDistance& pair : collision.obstacle_pairs) {
    const double d = pair.closest.distance;
    if (report) report->min_obstacle_distance = std::min(report->min_obstacle_distance, d);
    if (!leg_segment_[swing][pair.segment]) continue;
    if (report) report->min_swing_obstacle_distance =
        std::min(report->min_swing_obstacle_distance, d);
    if (!pair.evaluated || d >= options_.obstacle.activation_distance) continue;
    cost += options_.obstacle.value(d);
    if (report) ++report->active_pairs;
    push(pair.segment, pair.closest.p_core_A, options_.obstacle.slope(d) * pair.closest.n_BA);
  }
  // Swing leg against stance leg: both segments move, B with the opposite push.
  for (const geometry::PairDistance& pair : collision.self_pairs) {
    const bool a_swing = leg_segment_[swing][pair.segment], b_swing = leg_segment_[swing][pair.other];
    const bool a_stance = leg_segment_[stance][pair.segment],
               b_stance = leg_segment_[stance][pair.other];
    if (!((a_swing && b_stance) || (a_stance && b_swing))) continue;
    const double d = pair.closest.distance;
    if (!pair.evaluated || d >= options_.self.activation_distance) continue;
    cost += options_.self.value(d);
    if (report) ++report->active_pairs;
    const Eigen::Vector3d f = options_.self.slope(d) * pair.closest.n_BA;
    push(pair.segment, pair.closest.p_core_A, f);
    push(pair.other, pair.closest.p_core_B, -f);
  }
  for (std::size_t s = 0; s < force_.size(); ++s) {
    if (force_[s].isZero(0.0) && moment_[s].isZero(0.0)) continue;
    frame_jacobian(*model_, kin, collision_->segments[s].body, J_p_);
    grad_q_.noalias() += J_p_.topRows<3>().transpose() * force_[s];
    grad_q_.noalias() += J_p_.bottomRows<3>().transpose() * moment_[s];
  }
  // Joint limits of the chain stance foot -> swing foot (both legs).
  const double b = options_.limit_buffer;
  for (int side = 0; side < 2; ++side) {
    for (int j : leg_joints_[side]) {
      const Joint& joint = model_->joint(j);
      const double over_upper = q[j] - (joint.soft_upper - b);
      const double over_lower = (joint.soft_lower + b) - q[j];
      if (over_upper > 0.0) {
        cost += 0.5 * options_.limit_weight * over_upper * over_upper / b;
        grad_q_[6 + j] += options_.limit_weight * over_upper / b;
      }
      if (over_lower > 0.0) {
        cost += 0.5 * options_.limit_weight * over_lower * over_lower / b;
        grad_q_[6 + j] -= options_.limit_weight * over_lower / b;
      }
      // Past the software limit, towards the hardware limit: the steeper part.
      const double past_upper = q[j] - joint.soft_upper, past_lower = joint.soft_lower - q[j];
      const double inset_upper = joint.upper - joint.soft_upper,
                   inset_lower = joint.soft_lower - joint.lower;
      if (past_upper > 0.0 && inset_upper > 0.0) {
        cost += 0.5 * options_.hard_limit_weight * past_upper * past_upper / inset_upper;
        grad_q_[6 + j] += options_.hard_limit_weight * past_upper / inset_upper;
      }
      if (past_lower > 0.0 && inset_lower > 0.0) {
        cost += 0.5 * options_.hard_limit_weight * past_lower * past_lower / inset_lower;
        grad_q_[6 + j] -= options_.hard_limit_weight * past_lower / inset_lower;
      }
    }
  }
  return cost;
}

double Rca::evaluate_cost(const KinematicsData& kin, const geometry::CollisionResult& collision,
                          int swing_foot, const Eigen::VectorXd& q, Eigen::VectorXd* gradient) {
  const double c = accumulate(kin, collision, swing_foot, q, nullptr);
  if (gradient) *gradient = grad_q_;
  return c;
}

void Rca::apply(const KinematicsData& kin, const geometry::CollisionResult& collision,
                const Eigen::VectorXd& q, const SwingContext& swing, double dt,
                TaskReference& ref, RcaReport& report) {
  report = RcaReport{};
  if (!options_.enabled || swing.foot < 0 || swing.foot > 1) {
    for (const geometry::PairDistance& pair : collision.obstacle_pairs) {
      report.min_obstacle_distance = std::min(report.min_obstacle_distance, pair.closest.distance);
    }
    reset();
    return;
  }
  if (swing.foot != foot_) {  // a new swing starts from the ideal reference
    reset();
    foot_ = swing.foot;
  }
  const int f = swing.foot;
  cost_ = accumulate(kin, collision, f, q, &report);

  // (S J)^#T grad H = (J_F W^-1 J_F^T)^-1 J_F W^-1 grad H: the task-space gradient of the swing
  // sole's six coordinates (J_F: its frame Jacobian; W^-1 as the controller weights).
  frame_jacobian(*model_, kin, sole_[f], J_F_);
  wg_ = w_inv_.cwiseProduct(grad_q_);
  JW_.noalias() = J_F_ * w_inv_.asDiagonal();
  A_.noalias() = JW_ * J_F_.transpose();
  llt_.compute(A_);
  grad_x_.noalias() = J_F_ * wg_;
  if (llt_.info() == Eigen::Success) {
    llt_.solveInPlace(grad_x_);
  } else {
    grad_x_.setZero();
  }
  if (!grad_x_.allFinite()) grad_x_.setZero();
  grad_x_.tail<3>() *= options_.rotation_scale;
  const double a = options_.filter_time > 0.0 ? std::min(1.0, dt / options_.filter_time) : 1.0;
  filtered_ += a * (grad_x_ - filtered_);

  if (!returning_ && swing.phase >= options_.return_fraction) {
    // Equation 14: plan e_F back to zero by touch-down, overshoot-free: a quintic from
    // (e0, v0, 0) to rest never crosses zero when v0 T >= -2.5 e0 (per coordinate), so a
    // velocity towards zero is limited to that.
    returning_ = true;
    return_t_ = 0.0;
    return_T_ = std::max(swing.time_left, dt);
    return_e0_ = e_;
    for (int i = 0; i < 6; ++i) {
      double V = de_[i] * return_T_;
      if (V * e_[i] < 0.0 && std::abs(V) > 2.5 * std::abs(e_[i])) {
        V = -2.5 * e_[i];
      }
      if (e_[i] == 0.0) V = 0.0;
      return_v0_[i] = V;
    }
  }
  if (returning_) {
    return_t_ += dt;
    const double u = std::min(1.0, return_t_ / return_T_);
    for (int i = 0; i < 6; ++i) {
      e_[i] = return_value(return_e0_[i], return_v0_[i], u);
      de_[i] = return_slope(return_e0_[i], return_v0_[i], u) / return_T_;
    }
  } else {
    // Equation 12 with H_att = 0.5 k |e_F|^2: edot = -(S J)^#T grad (H_coll + H_limit) - k e_F.
    // Speed and acceleration limited: a jump of the modification's velocity would be a jerk of
    // the swing leg (and of the ZMP).
    const Vector6d target = -filtered_ - options_.attractor_gain * e_;
    const double dv = options_.max_acceleration * dt;
    for (int i = 0; i < 6; ++i) {
      const double v = std::clamp(target[i], -options_.max_speed, options_.max_speed);
      de_[i] = std::clamp(v, de_[i] - dv, de_[i] + dv);
    }
    // Near the floor the modification does not push the sole down (the floor clamp below
    // would stop it within a cycle: a jump of the foot's velocity).
    if (last_clearance_ < kFloorBand) de_[2] = std::max(de_[2], 0.0);
    e_ += dt * de_;
  }
  // w1 = w0 + e_F for the swing sole (orientation: the rotation vector applied in W).
  Eigen::Isometry3d& X = ref.X_WF[f];
  const Eigen::Vector3d p0 = X.translation();
  const Eigen::Matrix3d R0 = X.linear();
  X.translation() = p0 + e_.head<3>();
  const double angle = e_.tail<3>().norm();
  if (angle > 1e-12) {
    X.linear() = Eigen::AngleAxisd(angle, e_.tail<3>() / angle).toRotationMatrix() * R0;
  }
  // The reach: the modified ankle (the achieved ankle's offset from the sole carried onto the
  // modified sole) no farther from the hip than max_reach of the leg's length, or than the
  // ideal ankle where that is farther; beyond, e_F's outward part is taken back along the hip
  // to ankle direction.
  if (options_.max_reach > 0.0) {
    const Eigen::Vector3d hip = kin.X_WB[hip_[f]].translation();
    const Eigen::Vector3d ankle_F =
        kin.X_WB[sole_[f]].inverse() * kin.X_WB[ankle_[f]].translation();
    const Eigen::Vector3d ideal = R0 * ankle_F + p0;
    const Eigen::Vector3d ankle = X * ankle_F;
    const double reach = std::max(options_.max_reach * leg_length_[f], (ideal - hip).norm());
    const double d = (ankle - hip).norm();
    if (d > reach && d > 1e-9) {
      const Eigen::Vector3d u = (ankle - hip) / d;
      e_.head<3>() -= (d - reach) * u;
      X.translation() -= (d - reach) * u;
      const double outward = de_.head<3>().dot(u);
      if (outward > 0.0) de_.head<3>() -= outward * u;
      ++report.reach_clamps;
    }
  }
  // The floor: no corner of the modified sole below the lower of the ideal sole's lowest corner
  // and floor_margin (the ideal reference itself never goes below the floor).
  const auto lowest = [&](const Eigen::Isometry3d& pose) {
    double z = 1e9;
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0}) {
        const Eigen::Vector3d c(sx * half_length_, sy * half_width_, 0.0);
        z = std::min(z, (pose * c).z());
      }
    }
    return z;
  };
  Eigen::Isometry3d X0 = Eigen::Isometry3d::Identity();
  X0.linear() = R0;
  X0.translation() = p0;
  // While returning, the quintic brings e_F to zero and the clamp must not lift it past zero
  // (an overshoot): there the margin lifts e_F's height only as far as zero, and the floor itself
  // bounds the rest. (With only the floor as the bound while returning, the achieved foot,
  // lagging a modified reference that descended and rolled, went 1.3 mm under the floor:
  // perception suite seed 38.)
  const double floor = std::min(options_.floor_margin, lowest(X0));
  double lift = floor - lowest(X);
  if (returning_) {
    lift = std::max(std::min(lift, std::max(0.0, -e_[2])), std::min(0.0, lowest(X0)) - lowest(X));
  }
  if (lift > 0.0) {
    e_[2] += lift;
    X.translation().z() += lift;
    if (!returning_) de_[2] = std::max(de_[2], 0.0);
    ++report.floor_clamps;
  }
  last_clearance_ = lowest(X) - floor;
  report.active = true;
  report.returning = returning_;
  report.error = e_;
  ref.v_WF[f] += de_.head<3>();
  ref.w_WF[f] += de_.tail<3>();
}

}  // namespace hurdle::walking
