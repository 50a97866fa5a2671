#include "walking/walk.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "geometry/check.hpp"
#include "walking/walk_internal.hpp"

namespace hurdle::walking {

Eigen::VectorXd nominal_posture(const RobotModel& m) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(m.joint_count());
  for (const std::string side : {"left", "right"}) {
    q[m.joint_index(side + "_hip_flexion")] = -0.45;
    q[m.joint_index(side + "_knee")] = 0.90;
    q[m.joint_index(side + "_ankle_flexion")] = -0.45;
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
  r.p_WCm = s.p_WCm;
  r.v_WCm = s.v_WCm;
  r.R_WT =
      Eigen::AngleAxisd(std::atan2(sin_sum, cos_sum), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  r.w_WT = Eigen::Vector3d(0.0, 0.0, 0.5 * (s.w_WF[0].z() + s.w_WF[1].z()));
  return r;
}

void WalkOptions::validate() const {
  limits.validate();
  pattern.validate();
  controller.validate();
  ssta.validate();
  for (std::size_t i = 0; i < obstacle_events.size(); ++i) {
    const ObstacleEvent& e = obstacle_events[i];
    const std::string at = "WalkOptions: obstacle_events[" + std::to_string(i) + "]";
    geometry::check_in_range(at.c_str(), "t [s]", e.t, 0.0, 1e6);
    if (e.kind != ObstacleEvent::Kind::kRemove && e.obstacle.ssvs_W.empty()) {
      throw std::invalid_argument(at + ": expected at least one SSV for obstacle " +
                                  std::to_string(e.obstacle.id) + ", got none");
    }
  }
  geometry::check_in_range("WalkOptions", "stop_task_error", stop_task_error, 1e-6, 1.0);
  if (std::abs(pattern.sample_time - controller.dt) > 1e-12) {
    throw std::invalid_argument(
        "WalkOptions: pattern.sample_time (" + std::to_string(pattern.sample_time) +
        ") must equal controller.dt (" + std::to_string(controller.dt) + ")");
  }
}

const char* to_string(Avoidance a) {
  switch (a) {
    case Avoidance::kNone:
      return "none";
    case Avoidance::kSsta:
      return "ssta";
    case Avoidance::kRca:
      return "rca";
    case Avoidance::kBoth:
      return "both";
  }
  return "?";
}

Avoidance avoidance_from_string(const std::string& s) {
  if (s == "none") return Avoidance::kNone;
  if (s == "ssta") return Avoidance::kSsta;
  if (s == "rca") return Avoidance::kRca;
  if (s == "both") return Avoidance::kBoth;
  throw std::invalid_argument("avoidance: expected none, ssta, rca or both, got '" + s + "'");
}

ControllerOptions rca_controller_options() {
  ControllerOptions c;
  c.rca.enabled = true;
  return c;
}

namespace {

double elapsed_ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since)
      .count();
}

// Stage 1, plan: the pattern of the footsteps, phase by phase, each swing changed by its edit.
void plan_pattern(WalkingPatternGenerator& generator, const std::vector<Footstep>& footsteps,
                  const std::vector<SwingEdit>& edits, const FootPose& left,
                  const FootPose& right, double foot_length) {
  generator.reset(left, right, static_cast<int>(footsteps.size()));
  for (std::size_t i = 0; i < footsteps.size(); ++i) {
    generator.add_footstep(footsteps[i]);
    if (i < edits.size() && edits[i].mode != SwingMode::kNone) {
      const int k = static_cast<int>(i);
      generator.set_swing_points(k, adapt_swing(generator.swing_points(k), edits[i], foot_length));
    }
  }
  generator.finish();
  while (!generator.done()) {
    if (generator.plan_step().empty() && !generator.done()) {
      throw std::logic_error("run_walk: the pattern generator made no progress");
    }
  }
  if (generator.samples().empty()) throw std::logic_error("run_walk: the pattern is empty");
}


}  // namespace

namespace internal {

SwingContext swing_context(const TaskSample& s) {
  SwingContext c;
  if (!s.double_support) {
    c.foot = index(other(s.stance));
    c.phase = s.swing_phase;
    c.time_left = s.swing_time_left;
  }
  return c;
}

bool control_cycle(const WalkingPatternGenerator& generator, const TaskSample& s,
                   RmrcController& controller, const WalkOptions& options, WalkReport& rep,
                   bool& in_contact, WalkSample& w, RobotState& state) {
  w = WalkSample{};
  w.t = s.t;
  w.ideal = to_task_reference(s);
  w.zmp_ref = s.zmp_ref;
  w.zmp = s.zmp;
  w.double_support = s.double_support;
  w.step = s.step;
  w.zmp_margin = signed_distance(generator.support_polygon(s), s.zmp);
  w.achieved = controller.achieved();  // w(q) at the start of this cycle
  state = controller.state();          // same size: no allocation after the first
  const auto t0 = std::chrono::steady_clock::now();
  w.cycle = controller.step(w.ideal, swing_context(s));
  w.cycle_time_us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  w.modified = controller.modified_reference();
  // Culled pairs report a lower bound of their distance: the least over all pairs bounds the
  // clearance from below even when none was evaluated.
  for (const geometry::PairDistance& p : controller.self_collision().obstacle_pairs) {
    w.min_obstacle_distance = std::min(w.min_obstacle_distance, p.closest.distance);
  }
  if (const geometry::PairDistance* p = controller.self_collision().closest_obstacle_pair()) {
    // The state the cycle started from was measured before the step; after it the result
    // belongs to the new state, which the next sample reports.
    w.closest_segment = p->segment;
    w.closest_obstacle = p->obstacle_id;
    w.closest_p_W = p->closest.p_surface_A;
  }
  rep.max_task_error_m = std::max(rep.max_task_error_m, w.cycle.position_error);
  rep.max_task_error_rad = std::max(rep.max_task_error_rad, w.cycle.orientation_error);
  rep.min_self_distance_m = std::min(rep.min_self_distance_m, w.cycle.min_self_distance);
  rep.min_joint_limit_margin_rad =
      std::min(rep.min_joint_limit_margin_rad, w.cycle.min_limit_margin);
  rep.min_zmp_margin_m = std::min(rep.min_zmp_margin_m, w.zmp_margin);
  if (w.min_obstacle_distance < rep.min_clearance_m) {
    rep.min_clearance_m = w.min_obstacle_distance;
    rep.closest_t = w.t + options.controller.dt;
    if (w.closest_segment >= 0) {
      rep.closest_link = controller.collision().segments[w.closest_segment].body_name;
    } else {
      rep.closest_link.clear();
    }
    rep.closest_obstacle = w.closest_obstacle;
    rep.closest_p_W = w.closest_p_W;
  }
  const bool contact = w.min_obstacle_distance < 0.0;
  if (contact) ++rep.contact_cycles;
  if (contact && !in_contact) ++rep.collisions;
  in_contact = contact;
  rep.ssv_min_clearance_m = rep.min_clearance_m;
  rep.ssv_contact_cycles = rep.contact_cycles;
  for (int f = 0; f < 2; ++f) {
    rep.max_swing_height_m[f] =
        std::max(rep.max_swing_height_m[f], w.achieved.X_WF[f].translation().z());
    // Sideways against the straight line between the swing's lift-off and touch-down.
    if (!s.double_support && f == index(other(s.stance)) && s.step >= 0) {
      const double y_line = 0.5 * (generator.swing_points(s.step).w.front()(1) +
                                   generator.swing_points(s.step).w.back()(1));
      rep.max_lateral_shift_m[f] = std::max(
          rep.max_lateral_shift_m[f], std::abs(w.achieved.X_WF[f].translation().y() - y_line));
    }
    rep.max_rca_shift_m[f] =
        std::max(rep.max_rca_shift_m[f],
                 (w.modified.X_WF[f].translation() - w.ideal.X_WF[f].translation()).norm());
  }
  if (!w.cycle.ok) {
    rep.completed = false;
    rep.stop_reason = "control cycle at t = " + std::to_string(s.t) +
                      " s failed (singular task Jacobian or non-finite reference); robot stopped";
    return false;
  }
  if (w.cycle.min_limit_margin < -kSoftwareLimitInset) {
    rep.completed = false;
    const int j = w.cycle.min_limit_joint;
    rep.stop_reason = "joint " +
                      (j >= 0 && j < controller.model().joint_count()
                           ? controller.model().joint(j).name
                           : std::string("?")) +
                      " reached its hardware limit at t = " + std::to_string(s.t) +
                      " s: the reference needs more than the joint range; robot stopped";
    return false;
  }
  if (w.cycle.position_error > options.stop_task_error) {
    rep.completed = false;
    rep.stop_reason = "task error " + std::to_string(w.cycle.position_error) + " m at t = " +
                      std::to_string(s.t) + " s exceeds stop_task_error (" +
                      std::to_string(options.stop_task_error) +
                      " m): the reference left the legs' reach; robot stopped";
    return false;
  }
  return true;
}

void apply_event(RmrcController& controller, const ObstacleEvent& e,
                 std::vector<Obstacle>& models) {
  switch (e.kind) {
    case ObstacleEvent::Kind::kAdd:
      controller.add_obstacle(e.obstacle.id, e.obstacle.ssvs_W);
      models.push_back(e.obstacle);
      break;
    case ObstacleEvent::Kind::kUpdate:
      controller.update_obstacle(e.obstacle.id, e.obstacle.ssvs_W);
      break;
    case ObstacleEvent::Kind::kRemove:
      controller.remove_obstacle(e.obstacle.id);
      break;
  }
}

}  // namespace internal

namespace {

// Stage 3, cycle: every 2 ms, w0 -> (RCA) w1 -> RMRC; stops safely on a failed cycle, a joint at
// its hardware limit or a task error beyond the options' bound.
void run_cycles(const WalkingPatternGenerator& generator, RmrcController& controller,
                const WalkOptions& options, WalkLog& log, std::vector<double>& cycle_times,
                std::vector<double>& rca_times) {
  WalkReport& rep = log.report;
  const std::vector<TaskSample>& samples = generator.samples();
  log.samples.reserve(samples.size());
  log.states.reserve(samples.size());
  cycle_times.reserve(samples.size());
  rep.completed = true;
  bool in_contact = false;
  std::size_t next_event = 0;
  // In time order, events at the same time in the order given (std::sort with the index as the
  // tie-break: stable_sort's temporary buffer comes from the nothrow operator new).
  std::vector<std::size_t> order(options.obstacle_events.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const double ta = options.obstacle_events[a].t, tb = options.obstacle_events[b].t;
    return ta < tb || (ta == tb && a < b);
  });
  std::vector<ObstacleEvent> events;
  events.reserve(order.size());
  for (std::size_t i : order) events.push_back(options.obstacle_events[i]);
  for (const TaskSample& s : samples) {
    for (; next_event < events.size() && events[next_event].t <= s.t + 1e-12; ++next_event) {
      internal::apply_event(controller, events[next_event], log.obstacle_models);
    }
    log.samples.emplace_back();
    log.states.emplace_back();
    const bool go = internal::control_cycle(generator, s, controller, options, rep, in_contact,
                                            log.samples.back(), log.states.back());
    cycle_times.push_back(log.samples.back().cycle_time_us);
    if (log.samples.back().cycle.rca.active) rca_times.push_back(log.samples.back().cycle_time_us);
    if (!go) break;
  }
}

}  // namespace

namespace internal {

// Stage 4, report: the ZMP of the achieved motion (every body a point mass, accelerations by
// central differences over the recorded states), the final rest and the cycle times.
void finish_report(const RobotModel& model, const WalkingPatternGenerator& generator,
                   const WalkOptions& options, std::vector<double>& cycle_times,
                   std::vector<double>& rca_times, WalkLog& log) {
  WalkReport& rep = log.report;
  const std::vector<TaskSample>& samples = generator.samples();
  const double dt = options.controller.dt, g = options.pattern.gravity;
  KinematicsData data(model);
  std::vector<std::vector<Eigen::Vector3d>> com(3, std::vector<Eigen::Vector3d>(model.body_count()));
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
      rep.min_achieved_zmp_margin_m = std::min(rep.min_achieved_zmp_margin_m, w.zmp_achieved_margin);
    }
  }
  const std::size_t n = log.samples.size(), back = std::min<std::size_t>(n - 1, 50);
  rep.final_com_speed_mps =
      (log.samples[n - 1].achieved.p_WCm - log.samples[n - 1 - back].achieved.p_WCm).norm() /
      std::max(log.samples[n - 1].t - log.samples[n - 1 - back].t, 1e-9);
  rep.duration_s = log.samples.back().t;
  std::sort(cycle_times.begin(), cycle_times.end());
  rep.cycle_time_us = cycle_times[cycle_times.size() / 2];
  rep.cycle_time_max_us = cycle_times.back();
  if (!rca_times.empty()) {
    std::sort(rca_times.begin(), rca_times.end());
    rep.rca_cycle_time_us = rca_times[rca_times.size() / 2];
  }
}

}  // namespace internal

WalkLog walk_footsteps(const RobotModel& model, const CollisionModel& collision,
                       std::vector<Footstep> footsteps, std::vector<SwingEdit> edits,
                       std::vector<Obstacle> obstacles, const WalkOptions& input) {
  WalkOptions options = input;
  if (options.three_mass_from_model) set_three_mass_model(model, options.pattern);
  options.validate();
  WalkLog log;
  log.footsteps = std::move(footsteps);
  log.edits = std::move(edits);
  log.obstacle_models = std::move(obstacles);

  // Stage 1, plan.
  const auto plan_start = std::chrono::steady_clock::now();
  const FootPose left{0.0, 0.5 * options.limits.nominal_step_width, 0.0};
  const FootPose right{0.0, -0.5 * options.limits.nominal_step_width, 0.0};
  WalkingPatternGenerator generator(options.pattern);
  plan_pattern(generator, log.footsteps, log.edits, left, right, options.limits.foot_length);
  log.report.planning_time_ms = elapsed_ms(plan_start);

  // Stage 2, settle: at rest on the first sample's reference, the obstacles in the environment.
  const Eigen::VectorXd posture = nominal_posture(model);
  RobotState initial;
  initial.q = posture;
  ControllerOptions controller_options = options.controller;
  controller_options.rca.enabled = controller_options.rca.enabled &&
                                   (options.avoidance == Avoidance::kRca ||
                                    options.avoidance == Avoidance::kBoth);
  RmrcController controller(model, collision, controller_options, initial, posture);
  for (const Obstacle& o : log.obstacle_models) controller.add_obstacle(o.id, o.ssvs_W);
  const CycleReport settled = controller.settle(to_task_reference(generator.samples().front()));
  if (!settled.ok || settled.position_error > 1e-6) {
    throw std::runtime_error("run_walk: the robot cannot stand on the first reference");
  }
  controller.reset_rca();

  WalkReport& rep = log.report;
  rep.steps = static_cast<int>(log.footsteps.size());
  rep.min_self_distance_m = rep.min_joint_limit_margin_rad = rep.min_zmp_margin_m =
      std::numeric_limits<double>::infinity();
  std::vector<double> cycle_times, rca_times;
  run_cycles(generator, controller, options, log, cycle_times, rca_times);  // stage 3
  internal::finish_report(model, generator, options, cycle_times, rca_times, log);  // stage 4
  return log;
}

WalkLog run_walk(const RobotModel& model, const CollisionModel& collision,
                 const std::vector<WalkCommand>& commands, const WalkOptions& options) {
  options.limits.validate();
  const FootPose left{0.0, 0.5 * options.limits.nominal_step_width, 0.0};
  const FootPose right{0.0, -0.5 * options.limits.nominal_step_width, 0.0};
  StepPlanner planner(options.limits, left, right);
  std::vector<Footstep> steps = planner.plan(commands);
  return walk_footsteps(model, collision, std::move(steps), {}, {}, options);
}

namespace {
WalkLog run_walk_impl_plain(const RobotModel& model, const CollisionModel& collision,
                            double distance, double step_length, std::vector<Obstacle> obstacles,
                            const WalkOptions& options) {
  const FootPose left{0.0, 0.5 * options.limits.nominal_step_width, 0.0};
  const FootPose right{0.0, -0.5 * options.limits.nominal_step_width, 0.0};
  StepPlanner planner(options.limits, left, right);
  const WalkCommand command = WalkCommand::walk_steps(distance, step_length);
  std::vector<Footstep> steps = planner.plan(std::span<const WalkCommand>(&command, 1));
  return walk_footsteps(model, collision, std::move(steps), {}, std::move(obstacles), options);
}
}  // namespace

WalkLog run_obstacle_walk(const RobotModel& model, const CollisionModel& collision,
                          double distance, double step_length, std::vector<Obstacle> obstacles,
                          const WalkOptions& options) {
  options.limits.validate();
  const bool ssta = options.avoidance == Avoidance::kSsta || options.avoidance == Avoidance::kBoth;
  if (!ssta) {
    WalkLog log =
        run_walk_impl_plain(model, collision, distance, step_length, std::move(obstacles), options);
    return log;
  }
  SstaPlan plan =
      plan_ssta(0.0, distance, step_length, obstacles, options.limits, options.ssta);
  WalkLog log = walk_footsteps(model, collision, std::move(plan.footsteps), std::move(plan.edits),
                               std::move(obstacles), options);
  log.obstacles = std::move(plan.obstacles);
  log.report.ssta_time_ms = plan.planning_time_ms;
  log.report.reached_goal = !plan.stops_early;
  log.report.ssta_stop_reason = plan.stop_reason;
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
  for (const char* foot : {"left", "right"}) {
    for (const char* c : {"x", "y", "z", "roll", "pitch", "yaw"}) {
      traj << ",modified_" << foot << '_' << c;
    }
  }
  traj << ",zmp_ref_x,zmp_ref_y,zmp_x,zmp_y,zmp_margin,zmp_achieved_x,zmp_achieved_y,"
          "zmp_achieved_margin,double_support,task_error_m,"
          "task_error_rad,min_self_distance,min_obstacle_distance,rca_active,rca_active_pairs,"
          "cycle_time_us\n";
  for (const WalkSample& w : log.samples) {
    traj << w.t;
    for (const TaskReference* r : {&w.ideal, &w.achieved}) {
      for (int f = 0; f < 2; ++f) write_pose(traj, r->X_WF[f]);
      traj << ',' << r->p_WCm.x() << ',' << r->p_WCm.y() << ',' << r->p_WCm.z();
    }
    for (int f = 0; f < 2; ++f) write_pose(traj, w.modified.X_WF[f]);
    traj << ',' << w.zmp_ref.x() << ',' << w.zmp_ref.y() << ',' << w.zmp.x() << ',' << w.zmp.y()
         << ',' << w.zmp_margin << ',' << w.zmp_achieved.x() << ',' << w.zmp_achieved.y() << ','
         << w.zmp_achieved_margin << ',' << (w.double_support ? 1 : 0) << ','
         << w.cycle.position_error << ',' << w.cycle.orientation_error << ','
         << w.cycle.min_self_distance << ',' << w.min_obstacle_distance << ','
         << (w.cycle.rca.active ? 1 : 0) << ',' << w.cycle.rca.active_pairs << ','
         << w.cycle_time_us << '\n';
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
  report["reached_goal"] = r.reached_goal;
  report["ssta_stop_reason"] = r.ssta_stop_reason;
  report["min_clearance_m"] = r.min_clearance_m;
  report["min_clearance_source"] = r.min_clearance_source;
  report["ssv_min_clearance_m"] = r.ssv_min_clearance_m;
  report["ssv_contact_cycles"] = r.ssv_contact_cycles;
  if (r.min_floor_clearance_m < 1e8) report["min_floor_clearance_m"] = r.min_floor_clearance_m;
  report["contact_cycles"] = r.contact_cycles;
  report["collisions"] = r.collisions;
  report["rca_cycle_time_us"] = r.rca_cycle_time_us;
  report["closest"] = {{"t", r.closest_t},
                       {"link", r.closest_link},
                       {"obstacle", r.closest_obstacle},
                       {"p_W", {r.closest_p_W.x(), r.closest_p_W.y(), r.closest_p_W.z()}}};
  report["ssta_time_ms"] = r.ssta_time_ms;
  if (r.replans > 0) {
    report["replans"] = r.replans;
    report["replan_time_ms"] = r.replan_time_ms;
    report["replan_time_max_ms"] = r.replan_time_max_ms;
  }
  nlohmann::json feet;
  for (int f = 0; f < 2; ++f) {
    feet[name(static_cast<Side>(f))] = {{"max_swing_height_m", r.max_swing_height_m[f]},
                                        {"max_lateral_shift_m", r.max_lateral_shift_m[f]},
                                        {"max_rca_shift_m", r.max_rca_shift_m[f]}};
  }
  report["feet"] = feet;
  nlohmann::json obstacles = nlohmann::json::array();
  for (const ObstaclePlan& op : log.obstacles) {
    for (geometry::ObstacleId id : op.ids) {
      nlohmann::json o = {{"id", id},
                          {"decision", to_string(op.decision)},
                          {"box",
                           {{"center", {op.box.center.x(), op.box.center.y(), op.box.center.z()}},
                            {"size", {op.box.size.x(), op.box.size.y(), op.box.size.z()}},
                            {"yaw", op.box.yaw}}}};
      for (int f = 0; f < 2; ++f) {
        o["feet"][name(static_cast<Side>(f))] = {{"swing", to_string(op.swing[f])},
                                                 {"shift_m", op.shift[f]}};
      }
      if (!op.reason.empty()) o["reason"] = op.reason;
      obstacles.push_back(o);
    }
  }
  // Obstacles SSTA did not see in the path (or walks without SSTA).
  for (const Obstacle& m : log.obstacle_models) {
    bool listed = false;
    for (const ObstaclePlan& op : log.obstacles) {
      listed = listed || std::find(op.ids.begin(), op.ids.end(), m.id) != op.ids.end();
    }
    if (!listed) {
      obstacles.push_back({{"id", m.id},
                           {"decision", log.obstacles.empty() && !log.obstacle_models.empty()
                                            ? "no_ssta"
                                            : "not_in_path"},
                           {"feet", {{"left", {{"swing", "none"}}}, {"right", {{"swing", "none"}}}}}});
    }
  }
  report["obstacles"] = obstacles;
  std::ofstream out = open_for_writing(root / "report.json");
  out << report.dump(2) << '\n';
  if (!out) throw std::runtime_error("cannot write " + (root / "report.json").string());
}

}  // namespace hurdle::walking
