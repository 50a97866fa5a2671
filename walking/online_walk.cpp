#include "walking/online_walk.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "geometry/bounding_box.hpp"
#include "geometry/check.hpp"
#include "walking/walk_internal.hpp"

namespace hurdle::walking {
namespace {

WalkOptions prepared(const RobotModel& model, const WalkOptions& input) {
  WalkOptions o = input;
  o.obstacle_events.clear();
  if (o.three_mass_from_model) set_three_mass_model(model, o.pattern);
  o.validate();
  return o;
}

bool same_ssvs(const std::vector<geometry::Ssv>& a, const std::vector<geometry::Ssv>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].type() != b[i].type() || a[i].radius() != b[i].radius() ||
        a[i].vertices() != b[i].vertices()) {
      return false;
    }
  }
  return true;
}

bool overlap(double a0, double a1, double b0, double b1) { return a0 < b1 && b0 < a1; }
double overlap_by(double a0, double a1, double b0, double b1) {
  return std::min(a1, b1) - std::max(a0, b0);
}

// [m] a committed sole (where it lands, or the sweep of its swing) may overlap an obstacle
// model's bounding box by this much (in x and in y) and still count as clear: the box of SSVs is
// larger than the SSVs at their rounded edges, and perceived models grow by centimetres from view
// to view (measured on `hurdle run --scene course`: 6 mm by 17 mm into the box's model with 7 cm of
// true clearance).
constexpr double kLandingSlack = 0.02;

// [m] a footstep that moves its foot no farther than kInPlace is a step in place; one that moves
// it less than kCreep creeps (see OnlineWalk::replan): more than the closed loop's stop margin
// (SstaOptions::stop_margin, 3 cm), so that a stop moved by that margin (a model's top
// wavering about stop_margin_height) counts as creeping too.
constexpr double kInPlace = 0.005, kCreep = 0.05;

// How far footstep `f` moves its foot from where `feet` (index Side) have it [m], and whether it
// turns it (by more than 0.01 rad).
double moved(const std::array<FootPose, 2>& feet, const Footstep& f) {
  const FootPose& was = feet[index(f.swing)];
  return std::hypot(f.target.x - was.x, f.target.y - was.y);
}
bool turned(const std::array<FootPose, 2>& feet, const Footstep& f) {
  return std::abs(f.target.yaw - feet[index(f.swing)].yaw) > 0.01;
}
bool side_by_side(const std::array<FootPose, 2>& feet) {
  return std::abs(feet[0].x - feet[1].x) < 1e-9;
}

std::string metres(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f m", v);
  return b;
}

}  // namespace

OnlineWalk::OnlineWalk(const RobotModel& model, const CollisionModel& collision, double distance,
                       double step_length, const WalkOptions& options,
                       const OnlineWalkOptions& online)
    : model_(model),
      collision_(collision),
      options_(prepared(model, options)),
      distance_(distance),
      step_length_(step_length),
      ssta_(options.avoidance == Avoidance::kSsta || options.avoidance == Avoidance::kBoth),
      generator_(options_.pattern) {
  online.validate();
  waits_left_ = online.wait_steps;
  wait_overrun_ = online.wait_overrun;
  const double head_tilt = online.head_tilt;
  geometry::check_in_range("OnlineWalk", "distance [m]", distance, 0.0, 1e4);
  geometry::check_in_range("OnlineWalk", "step_length [m]", step_length, 0.01,
                           options_.limits.max_step_length);
  const double half_w = 0.5 * options_.limits.nominal_step_width;
  const FootPose left{0.0, half_w, 0.0}, right{0.0, -half_w, 0.0};
  if (ssta_) {
    SstaPlan plan = plan_ssta(0.0, distance, step_length, {}, options_.limits, options_.ssta);
    pending_ = std::move(plan.footsteps);
    pending_edits_ = std::move(plan.edits);
  } else {
    StepPlanner planner(options_.limits, left, right);
    const WalkCommand command = WalkCommand::walk_steps(distance, step_length);
    pending_ = planner.plan(std::span<const WalkCommand>(&command, 1));
    pending_edits_.assign(pending_.size(), SwingEdit{});
  }
  // Room for the re-plans' extra steps (overcome pairs, closing steps) without reallocating.
  const int expected_steps = 2 * static_cast<int>(pending_.size()) + 32;
  generator_.reset(left, right, expected_steps);
  committed_.reserve(expected_steps);
  committed_edits_.reserve(expected_steps);
  default_points_.reserve(expected_steps);

  // The first reference, as the generator's first sample will be: standing at rest, the CoM at
  // com_height over the feet's midpoint. The robot settles on it before anything is planned, so
  // that obstacles set before the first cycle are planned for exactly as run_obstacle_walk does.
  TaskSample first;
  first.p_WCm = Eigen::Vector3d(0.0, 0.0, options_.pattern.com_height);
  first.v_WCm.setZero();
  for (int f = 0; f < 2; ++f) {
    const FootPose& p = f == 0 ? left : right;
    first.p_WF[f] = Eigen::Vector3d(p.x, p.y, 0.0);
    first.v_WF[f].setZero();
    first.rpy_WF[f] = Eigen::Vector3d(0.0, 0.0, p.yaw);
    first.w_WF[f].setZero();
  }
  first.p_WCm.head<2>() = 0.5 * (first.p_WF[0].head<2>() + first.p_WF[1].head<2>());
  Eigen::VectorXd posture = nominal_posture(model);
  head_rate_ = online.head_tilt_rate;
  for (int j = 0; j < model.joint_count(); ++j) {
    if (model.joint(j).name == "head_tilt") head_joint_ = j;
  }
  if (head_joint_ >= 0) head_target_ = head_held_ = posture[head_joint_];
  if (head_tilt != 0.0) {
    const int j = model.joint_index("head_tilt");
    geometry::check_in_range("OnlineWalk", "head_tilt [rad] (the joint's software limits)",
                             head_tilt, model.joint(j).soft_lower, model.joint(j).soft_upper);
    posture[j] = head_tilt;
    head_target_ = head_held_ = head_tilt;
  }
  RobotState initial;
  initial.q = posture;
  ControllerOptions controller_options = options_.controller;
  controller_options.rca.enabled =
      controller_options.rca.enabled &&
      (options_.avoidance == Avoidance::kRca || options_.avoidance == Avoidance::kBoth);
  controller_ =
      std::make_unique<RmrcController>(model, collision, controller_options, initial, posture);
  const CycleReport settled = controller_->settle(to_task_reference(first));
  if (!settled.ok || settled.position_error > 1e-6) {
    throw std::runtime_error("OnlineWalk: the robot cannot stand on the first reference");
  }
  controller_->reset_rca();
  kin_ = std::make_unique<KinematicsData>(model);

  // The log, presized for the whole walk (states with q of the model's size), so that a cycle
  // only assigns.
  double walk_time = options_.pattern.start_hold_time + options_.pattern.start_shift_time +
                     options_.pattern.end_time;
  for (const Footstep& f : pending_) walk_time += f.step_time;
  // Re-plans may add steps, and the robot may mark time in front of an obstacle: growing the
  // log mid-walk copies it within one cycle (150 ms in a 34 s closed-loop course walk that
  // outgrew a 30 s estimate).
  walk_time +=
      16.0 * options_.ssta.overcome_step_time + online.wait_steps * options_.limits.step_time;
  const std::size_t capacity = static_cast<std::size_t>(walk_time / options_.controller.dt) + 64;
  log_.samples.resize(capacity);
  log_.states.assign(capacity, controller_->state());
  cycle_times_.reserve(capacity);
  rca_times_.reserve(capacity);
  WalkReport& rep = log_.report;
  rep.completed = true;
  rep.min_self_distance_m = rep.min_joint_limit_margin_rad = rep.min_zmp_margin_m =
      std::numeric_limits<double>::infinity();
  rep.closest_link.reserve(64);
  replans_.reserve(256);
}

OnlineWalk::~OnlineWalk() = default;

void OnlineWalkOptions::validate() const {
  geometry::check_in_range("OnlineWalkOptions", "head_tilt [rad]", head_tilt, -3.2, 3.2);
  geometry::check_in_range("OnlineWalkOptions", "head_tilt_rate [rad/s]", head_tilt_rate, 1e-3,
                           6.0);
  geometry::check_in_range("OnlineWalkOptions", "wait_overrun [m]", wait_overrun, 0.0, 10.0);
  if (wait_steps < 0 || wait_steps > 100) {
    throw std::invalid_argument("OnlineWalkOptions: wait_steps must be in [0, 100], got " +
                                std::to_string(wait_steps));
  }
}

double OnlineWalk::time() const {
  return static_cast<double>(next_sample_) * options_.controller.dt;
}

const RobotState& OnlineWalk::state() const { return controller_->state(); }

const KinematicsData& OnlineWalk::kinematics() const {
  forward_kinematics(model_, controller_->state(), *kin_);
  return *kin_;
}

void OnlineWalk::set_obstacles(std::vector<Obstacle> obstacles) {
  for (const Obstacle& o : obstacles) {
    if (o.ssvs_W.empty()) {
      throw std::invalid_argument(
          "OnlineWalk::set_obstacles: expected at least one SSV for "
          "obstacle " +
          std::to_string(o.id) + ", got none");
    }
  }
  bool changed = false;
  // Removed, then changed and added (the controller's environment throws on bad SSVs before
  // anything of the obstacle is kept).
  for (const Obstacle& old : obstacles_) {
    const bool kept = std::any_of(obstacles.begin(), obstacles.end(),
                                  [&](const Obstacle& o) { return o.id == old.id; });
    if (!kept) {
      controller_->remove_obstacle(old.id);
      changed = true;
    }
  }
  for (const Obstacle& o : obstacles) {
    auto it = std::find_if(obstacles_.begin(), obstacles_.end(),
                           [&](const Obstacle& p) { return p.id == o.id; });
    if (it == obstacles_.end()) {
      controller_->add_obstacle(o.id, o.ssvs_W);
      known_since_.emplace(o.id, committed_.size());
      changed = true;
    } else if (!same_ssvs(it->ssvs_W, o.ssvs_W)) {
      controller_->update_obstacle(o.id, o.ssvs_W);
      changed = true;
    }
  }
  obstacles_ = std::move(obstacles);
  if (changed && ssta_ && !stopped_) replan(time());
}

std::string OnlineWalk::check_committed(const std::vector<Obstacle>& obstacles,
                                        std::vector<SwingEdit>& refreshed, std::size_t unstarted,
                                        int* at) const {
  *at = -1;
  const double fl = options_.limits.foot_length, fw = options_.limits.foot_width;
  const double lm = options_.ssta.lateral_margin;
  const double half_w = 0.5 * options_.limits.nominal_step_width;
  std::array<FootPose, 2> feet{FootPose{0.0, half_w, 0.0}, FootPose{0.0, -half_w, 0.0}};
  for (std::size_t i = 0; i < committed_.size(); ++i) {
    const Footstep& s = committed_[i];
    const FootPose from = feet[index(s.swing)];
    const FootPose& to = s.target;
    feet[index(s.swing)] = to;
    // Footsteps under way or made: nothing can change them, and the robot's motion there is
    // RCA's (a model that grew over a foot that stands is the model's error, not a conflict).
    if (static_cast<int>(i) <= current_step_) continue;
    const bool planned = step_planned(static_cast<int>(i));
    for (const Obstacle& o : obstacles) {
      const geometry::AxisAlignedBox b = geometry::axis_aligned_box(o.ssvs_W);
      if (b.max.z() <= 0.0) continue;
      // An obstacle unknown when the footstep was committed came too late for it. One the
      // footstep was planned with whose model has since changed (perceived models grow and
      // shrink by centimetres) is RCA's once the footstep has begun or the footsteps before it
      // cannot be taken back; before that it is in the way as much as a new one.
      const auto since = known_since_.find(o.id);
      const bool unknown = since == known_since_.end() || i < since->second;
      const bool late = unknown || i >= unstarted;
      const std::string what = "obstacle " + std::to_string(o.id) +
                               (unknown ? " came too late: committed footstep "
                                        : " moved or grew into committed footstep ") +
                               std::to_string(i);
      if (late &&
          overlap_by(to.x - 0.5 * fl, to.x + 0.5 * fl, b.min.x(), b.max.x()) > kLandingSlack &&
          overlap_by(to.y - 0.5 * fw, to.y + 0.5 * fw, b.min.y(), b.max.y()) > kLandingSlack) {
        char where[160];
        std::snprintf(where, sizeof where,
                      " (lands at x %.3f, y %.3f m; the model spans x %.3f..%.3f, y %.3f..%.3f m)",
                      to.x, to.y, b.min.x(), b.max.x(), b.min.y(), b.max.y());
        *at = static_cast<int>(i);
        return what + " lands on it" + where;
      }
      const bool passes =
          overlap_by(std::min(from.x, to.x) - 0.5 * fl, std::max(from.x, to.x) + 0.5 * fl,
                     b.min.x(), b.max.x()) > kLandingSlack &&
          overlap_by(std::min(from.y, to.y) - 0.5 * fw, std::max(from.y, to.y) + 0.5 * fw,
                     b.min.y(), b.max.y()) > kLandingSlack;
      if (!passes) continue;
      SwingEdit& e = refreshed[i];
      const bool meant = e.mode != SwingMode::kNone &&
                         overlap(e.x_begin - 0.05, e.x_end + 0.05, b.min.x(), b.max.x());
      if (!meant) {
        if (!late) continue;
        *at = static_cast<int>(i);
        return what + " swings through it with no step over or around it";
      }
      if (planned) continue;  // its swing is final: RCA handles what changed
      // Refresh the edit for the model as now known (SSTA's rule: over the top by
      // over_clearance, around it by the lateral margin).
      e.x_begin = b.min.x();
      e.x_end = b.max.x();
      if (e.mode == SwingMode::kOver) {
        e.height = b.max.z() + options_.ssta.over_clearance;
        const double step = std::abs(to.x - from.x);
        const double limit = options_.ssta.over_height_limit(step);
        if (late && b.max.z() > limit) {
          *at = static_cast<int>(i);
          return what + " must now step over " + metres(b.max.z()) + ", higher than " +
                 metres(limit) + " (the highest on a " + metres(step) + " step)";
        }
      } else {
        const double mid_y = 0.5 * (from.y + to.y);
        // The side the swing passes on: its shift's, or for a swing already beside it (a
        // passage's footholds stand shifted, the edit's shift is 0) the side its line is on.
        const bool left = e.shift != 0.0 ? e.shift > 0.0 : mid_y > 0.5 * (b.min.y() + b.max.y());
        e.shift = left ? std::max(0.0, b.max.y() + lm + 0.5 * fw - mid_y)
                       : std::min(0.0, b.min.y() - lm - 0.5 * fw - mid_y);
        if (std::abs(e.shift) > options_.ssta.max_around_shift) {
          if (!late) {
            e.shift = std::clamp(e.shift, -options_.ssta.max_around_shift,
                                 options_.ssta.max_around_shift);
            continue;
          }
          *at = static_cast<int>(i);
          return what + " must now swing around it by " + metres(std::abs(e.shift)) +
                 ", more than " + metres(options_.ssta.max_around_shift);
        }
      }
    }
  }
  return {};
}

std::array<FootPose, 2> OnlineWalk::start_feet(std::size_t n) const {
  const double half_w = 0.5 * options_.limits.nominal_step_width;
  std::array<FootPose, 2> feet{FootPose{0.0, half_w, 0.0}, FootPose{0.0, -half_w, 0.0}};
  n = std::min(n, committed_.size());
  for (std::size_t i = 0; i < n; ++i) feet[index(committed_[i].swing)] = committed_[i].target;
  return feet;
}

void OnlineWalk::replan(double t) {
  const auto t0 = std::chrono::steady_clock::now();
  ReplanRecord rec;
  rec.t = t;
  rec.committed = static_cast<int>(committed_.size());
  std::vector<SwingEdit> refreshed = committed_edits_;
  const std::size_t unstarted = std::min<std::size_t>(
      committed_.size(), generator_.first_unstarted_step(static_cast<int>(next_sample_)));
  // SSTA's plan on from the feet the first n committed footsteps leave.
  const auto plan_after = [&](std::size_t n, SstaPlan* out) -> std::string {
    SstaStart start;
    start.feet = start_feet(n);
    start.next = n == 0 ? Side::kRight : other(committed_[n - 1].swing);
    start.margin_slack = n == 0 ? 0.0 : 0.5 * options_.ssta.safety_margin;
    const double goal = std::max({distance_, start.feet[0].x, start.feet[1].x});
    try {
      *out = plan_ssta(start, goal, step_length_, obstacles_, options_.limits, options_.ssta);
    } catch (const std::invalid_argument& e) {
      return std::string("SSTA found no plan on from the committed footsteps: ") + e.what();
    }
    return {};
  };
  // The refreshed swings of the first n committed footsteps into the generator.
  const auto apply_edits = [&](std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      const SwingEdit& a = refreshed[i];
      SwingEdit& b = committed_edits_[i];
      const bool same = a.mode == b.mode && a.height == b.height && a.shift == b.shift &&
                        a.x_begin == b.x_begin && a.x_end == b.x_end;
      if (same || step_planned(static_cast<int>(i))) continue;
      generator_.set_swing_points(static_cast<int>(i),
                                  adapt_swing(default_points_[i], a, options_.limits.foot_length));
      b = a;
    }
  };
  const auto take_back = [&] {
    // The footsteps that stay get their refreshed swings first: after the rewind the generator
    // keeps the one whose phase starts at the next cycle as begun.
    apply_edits(unstarted);
    rec.withdrawn = static_cast<int>(committed_.size() - unstarted);
    withdraw(unstarted);
    refreshed.resize(unstarted);
  };
  // Only obstacles unknown when a footstep was committed conflict with it here; the withdrawal
  // below also takes back unbegun footsteps that an obstacle they were planned with has moved
  // or grown into, when that finds a way on.
  int at = -1;
  std::string conflict = check_committed(obstacles_, refreshed, committed_.size(), &at);
  SstaPlan plan;
  if (!conflict.empty() && at >= static_cast<int>(unstarted)) {
    // A committed footstep not yet begun meets an obstacle that came too late for it: those
    // footsteps are taken back and planned again with what is now known.
    take_back();
    conflict = plan_after(unstarted, &plan);
  } else if (conflict.empty()) {
    conflict = plan_after(committed_.size(), &plan);
    std::vector<SwingEdit> again = committed_edits_;
    int moved_at = -1;
    const bool in_the_way =
        unstarted < committed_.size() &&
        !check_committed(obstacles_, again, unstarted, &moved_at).empty() &&
        moved_at >= static_cast<int>(unstarted);
    if (unstarted < committed_.size() && (!conflict.empty() || plan.stops_early || in_the_way)) {
      // No way on from where the committed footsteps end (no plan, or an obstacle right in
      // front of them), or an unbegun one lands on or swings through an obstacle that moved or
      // grew: from the footsteps not yet begun there may be a way on. Otherwise the committed
      // footsteps stay (RCA guards their swings).
      // Also when the way on from there is none either, but the committed footsteps would
      // carry the feet into the margin of the obstacle they stop before while the unbegun ones
      // can still stop in front of it (within wait_overrun of their stop): standing there, the
      // robot may mark time (OnlineWalkOptions::wait_steps) while the camera sees more, and a
      // model that shrinks lets it on (perception suite seed 36: six committed footsteps
      // walked up beside a sphere's model that then reached into the path, and the robot stood
      // for good).
      SstaPlan earlier;
      const bool overrun =
          !conflict.empty() || (plan.stops_early && plan.stop_overrun > wait_overrun_);
      if (plan_after(unstarted, &earlier).empty() &&
          (!earlier.stops_early || (overrun && earlier.stop_overrun <= wait_overrun_))) {
        take_back();
        plan = std::move(earlier);
        conflict.clear();
      }
    }
  }
  // Legs already within RCA's activation distance of the model of the obstacle they stop before
  // take no more creeping steps up to it (steps moving a foot 0.5-5 cm, kCreep): a model that
  // keeps changing moves the stop by a centimetre or so every few frames, and each such step,
  // committed while the model stood farther, swung when it had come nearer, RCA pushing the
  // swing away from it as far as the joints go (perception suite seeds 54 and 65: feet inching
  // up to a 0.5 m model, a swing ankle's flexion at its hardware limit). The committed ones not
  // yet begun are taken back (from where the feet they leave stand side by side) and the plan's
  // are dropped (below); the robot marks time there or stands.
  bool creep_stop = conflict.empty() && plan.stops_early && near_stop(plan);
  const auto creeps = [](const std::array<FootPose, 2>& feet, const Footstep& f) {
    const double d = moved(feet, f);
    return d > kInPlace && d < kCreep && !turned(feet, f);
  };
  if (creep_stop && rec.withdrawn == 0) {
    std::size_t first = committed_.size();
    while (first > unstarted && committed_edits_[first - 1].obstacle < 0 &&
           creeps(start_feet(first - 1), committed_[first - 1])) {
      --first;
    }
    while (first < committed_.size() && !side_by_side(start_feet(first))) ++first;
    if (first < committed_.size()) {
      apply_edits(first);
      rec.withdrawn = static_cast<int>(committed_.size() - first);
      withdraw(first);
      refreshed.resize(first);
      // The plan on from where the feet now stop (it stops before the same obstacle).
      plan = SstaPlan{};
      conflict = plan_after(first, &plan);
    }
  }
  creep_stop = creep_stop && conflict.empty() && plan.stops_early;
  if (conflict.empty()) {
    apply_edits(committed_.size());
    committed_edits_ = std::move(refreshed);
    if (plan.stops_early) {
      // A plan that stops before an obstacle from where the robot already stands ends in steps
      // in place: dropped, so that a model that keeps changing (every frame re-plans) does not
      // make the robot mark time for ever; it waits its wait_steps and stops.
      std::array<FootPose, 2> feet = start_feet();
      std::vector<bool> moves(plan.footsteps.size());
      for (std::size_t i = 0; i < plan.footsteps.size(); ++i) {
        const Footstep& f = plan.footsteps[i];
        moves[i] =
            (moved(feet, f) > kInPlace || turned(feet, f)) && !(creep_stop && creeps(feet, f));
        feet[index(f.swing)] = f.target;
      }
      while (!plan.footsteps.empty() && !moves[plan.footsteps.size() - 1]) {
        plan.footsteps.pop_back();
        if (plan.edits.size() > plan.footsteps.size()) plan.edits.pop_back();
      }
    }
    rec.planned = static_cast<int>(plan.footsteps.size());
    rec.stop = plan.stop_reason;
    pending_ = std::move(plan.footsteps);
    pending_edits_ = std::move(plan.edits);
    next_pending_ = 0;
    for (const ObstaclePlan& op : plan.obstacles) {
      auto it = std::find_if(decisions_.begin(), decisions_.end(), [&](const ObstaclePlan& d) {
        return d.ids.front() == op.ids.front();
      });
      if (it == decisions_.end()) {
        decisions_.push_back(op);
      } else if (!(op.at_start && it->decision != ObstacleDecision::kTooLarge)) {
        // A re-plan from feet already at or over an obstacle finds it "too large" to start
        // from; what the robot does there is the decision it committed to.
        *it = op;
      }
    }
    // Decisions stay when their obstacle leaves the environment (the tracker drops tracks the
    // robot has passed): they are what the robot did.
    log_.report.reached_goal = !plan.stops_early;
    log_.report.ssta_stop_reason = plan.stop_reason;
    plan_stops_early_ = plan.stops_early;
    stop_overrun_ = plan.stops_early ? plan.stop_overrun : 0.0;
    rec.adopted = true;
  } else {
    stop(conflict);
    rec.conflict = conflict;
  }
  // After a withdrawal the generator plans the phase under way again here, between cycles,
  // rather than in the next control cycle.
  if (rec.withdrawn > 0 && !over_) plan_ahead();
  rec.time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  replans_.push_back(rec);
}

void OnlineWalk::withdraw(std::size_t first) {
  generator_.rewind(static_cast<int>(first), static_cast<int>(next_sample_));
  planned_phases_ = generator_.planned_phases();
  committed_.resize(first);
  committed_edits_.resize(first);
  default_points_.resize(first);
  finished_ = false;
  // Every obstacle known now is known to the footsteps planned from here.
  for (auto& [id, since] : known_since_) since = std::min(since, first);
  pending_.clear();
  pending_edits_.clear();
  next_pending_ = 0;
}

void OnlineWalk::stop(const std::string& reason) {
  stopped_ = true;
  log_.report.reached_goal = false;
  log_.report.ssta_stop_reason = reason +
                                 "; the robot stops after its committed footsteps (RCA "
                                 "guards their swings)";
  pending_.clear();
  pending_edits_.clear();
  next_pending_ = 0;
  if (finished_) return;
  // A closing step brings the trailing foot beside the lead one, if its sole stays a safety
  // margin clear of every obstacle.
  const double half_w = 0.5 * options_.limits.nominal_step_width;
  const std::array<FootPose, 2> feet = start_feet();
  if (side_by_side(feet) || committed_.empty()) return;
  const Side trailing = feet[0].x < feet[1].x ? Side::kLeft : Side::kRight;
  const Side lead = other(trailing);
  Footstep close;
  close.swing = trailing;
  close.target = {feet[index(lead)].x, trailing == Side::kLeft ? half_w : -half_w, 0.0};
  close.step_height = options_.limits.step_height;
  close.step_time = options_.limits.step_time;
  const double fl = options_.limits.foot_length, fw = options_.limits.foot_width;
  const double m = options_.ssta.safety_margin;
  const FootPose& from = feet[index(trailing)];
  for (const Obstacle& o : obstacles_) {
    const geometry::AxisAlignedBox b = geometry::axis_aligned_box(o.ssvs_W);
    if (b.max.z() <= 0.0) continue;
    if (overlap(std::min(from.x, close.target.x) - 0.5 * fl - m, close.target.x + 0.5 * fl + m,
                b.min.x(), b.max.x()) &&
        overlap(close.target.y - 0.5 * fw - m, close.target.y + 0.5 * fw + m, b.min.y(),
                b.max.y())) {
      return;
    }
  }
  pending_.push_back(close);
  pending_edits_.push_back(SwingEdit{});
}

bool OnlineWalk::near_stop(const SstaPlan& plan) const {
  if (!plan.stops_early || recorded_ == 0) return false;
  const WalkSample& w = log_.samples[recorded_ - 1];
  if (w.min_obstacle_distance >= options_.controller.rca.obstacle.activation_distance) {
    return false;
  }
  for (const ObstaclePlan& op : plan.obstacles) {
    if (op.decision != ObstacleDecision::kTooLarge) continue;
    return std::find(op.ids.begin(), op.ids.end(), w.closest_obstacle) != op.ids.end();
  }
  return false;
}

void OnlineWalk::queue(std::size_t i) {
  const int k = static_cast<int>(committed_.size());
  generator_.add_footstep(pending_[i]);
  default_points_.push_back(generator_.swing_points(k));
  const SwingEdit e = i < pending_edits_.size() ? pending_edits_[i] : SwingEdit{};
  if (e.mode != SwingMode::kNone) {
    generator_.set_swing_points(
        k, adapt_swing(default_points_.back(), e, options_.limits.foot_length));
  }
  committed_.push_back(pending_[i]);
  committed_edits_.push_back(e);
}

bool OnlineWalk::feed() {
  if (finished_) return false;
  if (next_pending_ >= pending_.size()) {
    // Feet that stand well inside the obstacle's margin do not mark time
    // (OnlineWalkOptions::wait_overrun): the robot stands.
    if (plan_stops_early_ && !stopped_ && waits_left_ > 0 && !committed_.empty() &&
        stop_overrun_ <= wait_overrun_) {
      // Mark time in front of the obstacle: a step in place of the foot that would swing next.
      --waits_left_;
      Footstep s;
      s.swing = other(committed_.back().swing);
      s.target = start_feet()[index(s.swing)];
      s.step_height = options_.limits.step_height;
      s.step_time = options_.limits.step_time;
      pending_.push_back(s);
      pending_edits_.push_back(SwingEdit{});
      queue(next_pending_++);
      return true;
    }
    if (plan_stops_early_) stopped_ = true;  // the robot stays where SSTA stopped it
    generator_.finish();
    finished_ = true;
    return true;
  }
  // One footstep, and the steps over, around or beside an obstacle that follow it: committed
  // feet never stop halfway over an obstacle or right in front of it.
  const auto obstacle_of = [&](std::size_t j) {
    return j < pending_edits_.size() ? pending_edits_[j].obstacle : -1;
  };
  queue(next_pending_++);
  while (next_pending_ < pending_.size() && obstacle_of(next_pending_) >= 0) {
    queue(next_pending_++);
  }
  return true;
}

bool OnlineWalk::plan_ahead() {
  const std::vector<TaskSample>& samples = generator_.samples();
  while (next_sample_ >= samples.size()) {
    if (generator_.done()) return false;
    if (!generator_.plan_step().empty()) {
      ++planned_phases_;
      planned_last_ = true;
      continue;
    }
    if (!feed()) throw std::logic_error("OnlineWalk: the pattern generator made no progress");
  }
  return true;
}

void OnlineWalk::look(double head_tilt) {
  if (head_joint_ < 0) {
    throw std::invalid_argument("OnlineWalk::look: the model has no head_tilt joint");
  }
  const Joint& j = model_.joint(head_joint_);
  geometry::check_in_range("OnlineWalk::look", "head_tilt [rad] (the joint's software limits)",
                           head_tilt, j.soft_lower, j.soft_upper);
  head_target_ = head_tilt;
}

bool OnlineWalk::step() {
  planned_last_ = false;
  if (over_) return false;
  if (head_joint_ >= 0 && head_held_ != head_target_) {
    const double most = head_rate_ * options_.controller.dt;
    head_held_ += std::clamp(head_target_ - head_held_, -most, most);
    controller_->set_posture(head_joint_, head_held_);
  }
  if (!plan_ahead()) {
    over_ = true;
    return false;
  }
  const std::vector<TaskSample>& samples = generator_.samples();
  if (recorded_ == log_.samples.size()) {  // beyond the estimate: grow (allocates, rarely)
    log_.samples.resize(2 * recorded_);
    log_.states.resize(2 * recorded_, controller_->state());
  }
  const TaskSample& s = samples[next_sample_++];
  current_step_ = s.step;
  swinging_ = !s.double_support;
  WalkSample& w = log_.samples[recorded_];
  const bool go = internal::control_cycle(generator_, s, *controller_, options_, log_.report,
                                          in_contact_, w, log_.states[recorded_]);
  ++recorded_;
  cycle_times_.push_back(w.cycle_time_us);
  if (w.cycle.rca.active) rca_times_.push_back(w.cycle_time_us);
  if (!go) over_ = true;
  return go;
}

WalkLog OnlineWalk::finish() {
  if (finished_log_) throw std::logic_error("OnlineWalk::finish: called twice");
  finished_log_ = true;
  log_.samples.resize(recorded_);
  log_.states.resize(recorded_);
  log_.footsteps = committed_;
  log_.edits = committed_edits_;
  log_.obstacles = decisions_;
  log_.obstacle_models = obstacles_;
  WalkReport& rep = log_.report;
  rep.steps = static_cast<int>(committed_.size());
  if (recorded_ > 0) {
    internal::finish_report(model_, generator_, options_, cycle_times_, rca_times_, log_);
  }
  std::vector<double> t;
  t.reserve(replans_.size());
  rep.ssta_time_ms = 0.0;
  for (const ReplanRecord& r : replans_) {
    t.push_back(r.time_ms);
    rep.ssta_time_ms += r.time_ms;
  }
  rep.replans = static_cast<int>(t.size());
  if (!t.empty()) {
    std::sort(t.begin(), t.end());
    rep.replan_time_ms = t[t.size() / 2];
    rep.replan_time_max_ms = t.back();
  }
  return std::move(log_);
}

}  // namespace hurdle::walking
