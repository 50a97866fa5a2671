#include "walking/walk.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "geometry/check.hpp"

namespace hurdle::walking {

Eigen::VectorXd nominal_posture(const RobotModel& m) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(m.joint_count());
  for (const std::string side : {"left", "right"}) {
    q[m.joint_index(side + "_hip_flexion")] = -0.35;
    q[m.joint_index(side + "_knee")] = 0.70;
    q[m.joint_index(side + "_ankle_flexion")] = -0.35;
    q[m.joint_index(side + "_elbow")] = -0.30;
  }
  q[m.joint_index("left_shoulder_adduction")] = 0.15;  // arms slightly out (mirrored)
  q[m.joint_index("right_shoulder_adduction")] = -0.15;
  return q;
}

void set_three_mass_model(const RobotModel& model, WalkingOptions& pattern) {
  RobotState s;
  s.q = nominal_posture(model);
  KinematicsData data(model);
  forward_kinematics(model, s, data);
  const int sole = model.body_index("left_sole");
  const int hip = model.body_index("left_hip_rotation_link");
  double leg_mass = 0.0;
  Eigen::Vector3d leg_moment = Eigen::Vector3d::Zero();
  for (int i = 0; i < model.body_count(); ++i) {
    if (!model.is_ancestor(hip, i)) continue;
    leg_mass += model.body(i).mass;
    leg_moment += model.body(i).mass * (data.X_WB[i] * model.body(i).p_BCm);
  }
  const Eigen::Isometry3d& X_WF = data.X_WB[sole];
  pattern.leg_mass = leg_mass;
  pattern.torso_mass = model.total_mass() - 2.0 * leg_mass;
  pattern.p_FLeg = X_WF.inverse() * (leg_moment / leg_mass);
  pattern.p_FLeg.y() = 0.0;  // symmetric model: the left leg's lateral offset is numerical noise
  pattern.com_height = data.p_WCm.z() - X_WF.translation().z();
}

StepLimits lola_step_limits() {
  StepLimits limits;
  limits.max_step_length = 0.35;
  limits.max_step_height = 0.10;
  return limits;
}

TaskReference to_task_reference(const TaskSample& s) {
  TaskReference r;
  double sin_sum = 0.0, cos_sum = 0.0;
  for (int f = 0; f < 2; ++f) {
    r.X_WF[f].linear() = rotation_from_rpy(s.rpy_WF[f]);
    r.X_WF[f].translation() = s.p_WF[f];
    r.v_WF[f] = s.v_WF[f];
    r.w_WF[f] = s.w_WF[f];
    sin_sum += std::sin(s.rpy_WF[f].z());
    cos_sum += std::cos(s.rpy_WF[f].z());
  }
  r.p_WCm = s.p_WCom;
  r.v_WCm = s.v_WCom;
  r.R_WT =
      Eigen::AngleAxisd(std::atan2(sin_sum, cos_sum), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  r.w_WT = Eigen::Vector3d(0.0, 0.0, 0.5 * (s.w_WF[0].z() + s.w_WF[1].z()));
  return r;
}

void WalkOptions::validate() const {
  limits.validate();
  pattern.validate();
  controller.validate();
  geometry::check_in_range("WalkOptions", "stop_task_error", stop_task_error, 1e-6, 1.0);
  if (std::abs(pattern.sample_time - controller.dt) > 1e-12) {
    throw std::invalid_argument(
        "WalkOptions: pattern.sample_time (" + std::to_string(pattern.sample_time) +
        ") must equal controller.dt (" + std::to_string(controller.dt) + ")");
  }
}

WalkLog run_walk(const RobotModel& model, const CollisionModel& collision,
                 const std::vector<WalkCommand>& commands, const WalkOptions& input) {
  WalkOptions options = input;
  set_three_mass_model(model, options.pattern);
  options.validate();
  WalkLog log;

  // Plan: footsteps, then the pattern phase by phase.
  const auto plan_start = std::chrono::steady_clock::now();
  const FootPose left{0.0, 0.5 * options.limits.nominal_step_width, 0.0};
  const FootPose right{0.0, -0.5 * options.limits.nominal_step_width, 0.0};
  StepPlanner planner(options.limits, left, right);
  log.footsteps = planner.plan(commands);
  WalkingPatternGenerator generator(options.pattern);
  generator.reset(left, right, static_cast<int>(log.footsteps.size()));
  for (const Footstep& step : log.footsteps) generator.add_footstep(step);
  generator.finish();
  while (!generator.done()) {
    if (generator.plan_step().empty() && !generator.done()) {
      throw std::logic_error("run_walk: the pattern generator made no progress");
    }
  }
  const std::vector<TaskSample>& samples = generator.samples();
  log.report.planning_time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - plan_start)
          .count();
  if (samples.empty()) throw std::logic_error("run_walk: the pattern is empty");

  // Start at rest on the first sample's reference.
  const Eigen::VectorXd posture = nominal_posture(model);
  RobotState initial;
  initial.q = posture;
  RmrcController controller(model, collision, options.controller, initial, posture);
  const CycleReport settled = controller.settle(to_task_reference(samples.front()));
  if (!settled.ok || settled.position_error > 1e-6) {
    throw std::runtime_error("run_walk: the robot cannot stand on the first reference");
  }

  WalkReport& rep = log.report;
  rep.steps = static_cast<int>(log.footsteps.size());
  rep.min_self_distance_m = rep.min_joint_limit_margin_rad = rep.min_zmp_margin_m =
      std::numeric_limits<double>::infinity();
  log.samples.reserve(samples.size());
  log.states.reserve(samples.size());
  std::vector<double> cycle_times;
  cycle_times.reserve(samples.size());
  rep.completed = true;
  for (const TaskSample& s : samples) {
    WalkSample w;
    w.t = s.t;
    w.ideal = to_task_reference(s);
    w.zmp_ref = s.zmp_ref;
    w.zmp = s.zmp;
    w.double_support = s.double_support;
    w.zmp_margin = signed_distance(generator.support_polygon(s), s.zmp);
    w.achieved = controller.achieved();  // w(q) at the start of this cycle
    log.states.push_back(controller.state());
    const auto t0 = std::chrono::steady_clock::now();
    w.cycle = controller.step(w.ideal);
    w.cycle_time_us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    cycle_times.push_back(w.cycle_time_us);
    rep.max_task_error_m = std::max(rep.max_task_error_m, w.cycle.position_error);
    rep.max_task_error_rad = std::max(rep.max_task_error_rad, w.cycle.orientation_error);
    rep.min_self_distance_m = std::min(rep.min_self_distance_m, w.cycle.min_self_distance);
    rep.min_joint_limit_margin_rad =
        std::min(rep.min_joint_limit_margin_rad, w.cycle.min_limit_margin);
    rep.min_zmp_margin_m = std::min(rep.min_zmp_margin_m, w.zmp_margin);
    log.samples.push_back(w);
    if (!w.cycle.ok) {
      rep.completed = false;
      rep.stop_reason = "control cycle at t = " + std::to_string(s.t) +
                        " s failed (singular task Jacobian or non-finite reference); robot stopped";
      break;
    }
    if (w.cycle.min_limit_margin < -kSoftwareLimitInset) {
      rep.completed = false;
      rep.stop_reason = "a joint reached its hardware limit at t = " + std::to_string(s.t) +
                        " s: the reference needs more than the joint range; robot stopped";
      break;
    }
    if (w.cycle.position_error > options.stop_task_error) {
      rep.completed = false;
      rep.stop_reason = "task error " + std::to_string(w.cycle.position_error) +
                        " m at t = " + std::to_string(s.t) + " s exceeds stop_task_error (" +
                        std::to_string(options.stop_task_error) +
                        " m): the reference left the legs' reach; robot stopped";
      break;
    }
  }
  // The ZMP of the achieved motion: every body a point mass, accelerations by central
  // differences over the recorded states (interior samples).
  {
    const double dt = options.controller.dt, g = options.pattern.gravity;
    KinematicsData data(model);
    std::vector<std::vector<Eigen::Vector3d>> com(3,
                                                  std::vector<Eigen::Vector3d>(model.body_count()));
    const auto body_coms = [&](std::size_t k, std::vector<Eigen::Vector3d>& out) {
      forward_kinematics(model, log.states[k], data);
      for (int i = 0; i < model.body_count(); ++i) out[i] = data.X_WB[i] * model.body(i).p_BCm;
    };
    rep.min_achieved_zmp_margin_m = std::numeric_limits<double>::infinity();
    if (log.states.size() >= 3) {
      body_coms(0, com[0]);
      body_coms(1, com[1]);
      for (std::size_t k = 1; k + 1 < log.states.size(); ++k) {
        body_coms(k + 1, com[(k + 1) % 3]);
        const auto& prev = com[(k - 1) % 3];
        const auto& cur = com[k % 3];
        const auto& next = com[(k + 1) % 3];
        double num_x = 0.0, num_y = 0.0, den = 0.0;
        for (int i = 0; i < model.body_count(); ++i) {
          const double m = model.body(i).mass;
          if (m <= 0.0) continue;
          const Eigen::Vector3d a = (next[i] - 2.0 * cur[i] + prev[i]) / (dt * dt);
          num_x += m * (cur[i].x() * (a.z() + g) - cur[i].z() * a.x());
          num_y += m * (cur[i].y() * (a.z() + g) - cur[i].z() * a.y());
          den += m * (a.z() + g);
        }
        WalkSample& w = log.samples[k];
        w.zmp_achieved = Eigen::Vector2d(num_x / den, num_y / den);
        w.zmp_achieved_margin =
            signed_distance(generator.support_polygon(samples[k]), w.zmp_achieved);
        rep.min_achieved_zmp_margin_m =
            std::min(rep.min_achieved_zmp_margin_m, w.zmp_achieved_margin);
      }
    }
  }
  // Final rest: the achieved CoM speed over the last 100 ms.
  const std::size_t n = log.samples.size(), back = std::min<std::size_t>(n - 1, 50);
  rep.final_com_speed_mps =
      (log.samples[n - 1].achieved.p_WCm - log.samples[n - 1 - back].achieved.p_WCm).norm() /
      std::max(log.samples[n - 1].t - log.samples[n - 1 - back].t, 1e-9);
  rep.duration_s = log.samples.back().t;
  std::sort(cycle_times.begin(), cycle_times.end());
  rep.cycle_time_us = cycle_times[cycle_times.size() / 2];
  rep.cycle_time_max_us = cycle_times.back();
  return log;
}

namespace {

std::ofstream open_for_writing(const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  out.precision(9);
  return out;
}

Eigen::Vector3d rpy(const Eigen::Matrix3d& R) {
  // R = Rz(yaw) Ry(pitch) Rx(roll); pitch stays away from +-90 degrees for feet and torso.
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

void write_pose(std::ostream& out, const Eigen::Isometry3d& X) {
  const Eigen::Vector3d p = X.translation(), a = rpy(X.linear());
  out << ',' << p.x() << ',' << p.y() << ',' << p.z() << ',' << a.x() << ',' << a.y() << ','
      << a.z();
}

}  // namespace

void write_walk(const WalkLog& log, const RobotModel& model, const std::string& dir) {
  const std::filesystem::path root(dir);
  std::error_code ec;
  std::filesystem::create_directories(root, ec);
  if (ec) throw std::runtime_error("cannot create directory " + dir + ": " + ec.message());

  std::ofstream traj = open_for_writing(root / "trajectories.csv");
  traj << "t";
  for (const char* kind : {"ideal", "achieved"}) {
    for (const char* foot : {"left", "right"}) {
      for (const char* c : {"x", "y", "z", "roll", "pitch", "yaw"}) {
        traj << ',' << kind << '_' << foot << '_' << c;
      }
    }
    for (const char* c : {"x", "y", "z"}) traj << ',' << kind << "_com_" << c;
  }
  traj << ",zmp_ref_x,zmp_ref_y,zmp_x,zmp_y,zmp_margin,zmp_achieved_x,zmp_achieved_y,"
          "zmp_achieved_margin,double_support,task_error_m,"
          "task_error_rad,min_self_distance\n";
  for (const WalkSample& w : log.samples) {
    traj << w.t;
    for (const TaskReference* r : {&w.ideal, &w.achieved}) {
      for (int f = 0; f < 2; ++f) write_pose(traj, r->X_WF[f]);
      traj << ',' << r->p_WCm.x() << ',' << r->p_WCm.y() << ',' << r->p_WCm.z();
    }
    traj << ',' << w.zmp_ref.x() << ',' << w.zmp_ref.y() << ',' << w.zmp.x() << ',' << w.zmp.y()
         << ',' << w.zmp_margin << ',' << w.zmp_achieved.x() << ',' << w.zmp_achieved.y() << ','
         << w.zmp_achieved_margin << ',' << (w.double_support ? 1 : 0) << ','
         << w.cycle.position_error << ',' << w.cycle.orientation_error << ','
         << w.cycle.min_self_distance << '\n';
  }
  if (!traj) throw std::runtime_error("cannot write " + (root / "trajectories.csv").string());

  std::ofstream joints = open_for_writing(root / "joints.csv");
  joints << "t,base_x,base_y,base_z,base_qw,base_qx,base_qy,base_qz";
  for (const Joint& j : model.joints()) joints << ',' << j.name;
  joints << '\n';
  for (std::size_t k = 0; k < log.states.size(); ++k) {
    const RobotState& s = log.states[k];
    const Eigen::Quaterniond q(s.X_WB.linear());
    joints << log.samples[k].t << ',' << s.X_WB.translation().x() << ',' << s.X_WB.translation().y()
           << ',' << s.X_WB.translation().z() << ',' << q.w() << ',' << q.x() << ',' << q.y() << ','
           << q.z();
    for (int j = 0; j < s.q.size(); ++j) joints << ',' << s.q[j];
    joints << '\n';
  }
  if (!joints) throw std::runtime_error("cannot write " + (root / "joints.csv").string());

  const WalkReport& r = log.report;
  nlohmann::json report = {{"completed", r.completed},
                           {"stop_reason", r.stop_reason},
                           {"steps", r.steps},
                           {"duration_s", r.duration_s},
                           {"max_task_error_m", r.max_task_error_m},
                           {"max_task_error_rad", r.max_task_error_rad},
                           {"min_self_distance_m", r.min_self_distance_m},
                           {"min_joint_limit_margin_rad", r.min_joint_limit_margin_rad},
                           {"min_zmp_margin_m", r.min_zmp_margin_m},
                           {"min_achieved_zmp_margin_m", r.min_achieved_zmp_margin_m},
                           {"final_com_speed_mps", r.final_com_speed_mps},
                           {"cycle_time_us", r.cycle_time_us},
                           {"cycle_time_max_us", r.cycle_time_max_us},
                           {"planning_time_ms", r.planning_time_ms}};
  nlohmann::json steps = nlohmann::json::array();
  for (const Footstep& f : log.footsteps) {
    steps.push_back({{"swing", name(f.swing)},
                     {"x", f.target.x},
                     {"y", f.target.y},
                     {"yaw", f.target.yaw},
                     {"step_height", f.step_height},
                     {"step_time", f.step_time}});
  }
  report["footsteps"] = steps;
  std::ofstream out = open_for_writing(root / "report.json");
  out << report.dump(2) << '\n';
  if (!out) throw std::runtime_error("cannot write " + (root / "report.json").string());
}

}  // namespace hurdle::walking
