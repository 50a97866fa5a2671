#include "walking/step_planner.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "geometry/check.hpp"
#include "walking/support_polygon.hpp"

namespace hurdle::walking {

namespace {

constexpr double kSlack = 1e-9;  // rounding room when a split step lands exactly on a limit

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument(what); }

void check_range(const std::string& context, const char* what, double v, double lo, double hi,
                 const char* unit) {
  if (!std::isfinite(v) || v < lo - kSlack || v > hi + kSlack) {
    std::ostringstream s;
    s << context << ": " << what << " must be in [" << lo << ", " << hi << "] " << unit << ", got "
      << v;
    fail(s.str());
  }
}

double wrap_angle(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

FootPose beside(const FootPose& path, Side side, double width) {
  const double dy = side == Side::kLeft ? 0.5 * width : -0.5 * width;
  return {path.x - std::sin(path.yaw) * dy, path.y + std::cos(path.yaw) * dy, path.yaw};
}

}  // namespace

void StepLimits::validate() const {
  using geometry::check_in_range;
  const char* o = "StepLimits";
  check_in_range(o, "foot_length [m]", foot_length, 0.01, 1.0);
  check_in_range(o, "foot_width [m]", foot_width, 0.01, 1.0);
  check_in_range(o, "min_foot_clearance [m]", min_foot_clearance, 0.0, 0.5);
  check_in_range(o, "max_step_length [m]", max_step_length, 0.0, 2.0);
  check_in_range(o, "max_backward_step [m]", max_backward_step, 0.0, 2.0);
  check_in_range(o, "min_step_width [m]", min_step_width, foot_width + min_foot_clearance, 2.0);
  check_in_range(o, "max_step_width [m]", max_step_width, min_step_width, 2.0);
  check_in_range(o, "nominal_step_width [m]", nominal_step_width, min_step_width, max_step_width);
  check_in_range(o, "max_lateral_step [m]", max_lateral_step, 0.0,
                 max_step_width - nominal_step_width);
  check_in_range(o, "max_turn [rad]", max_turn, 0.0, std::numbers::pi / 2);
  check_in_range(o, "max_step_height [m]", max_step_height, 0.0, 1.0);
  check_in_range(o, "step_height [m]", step_height, 0.0, max_step_height);
  check_in_range(o, "min_step_time [s]", min_step_time, 0.05, 60.0);
  check_in_range(o, "max_step_time [s]", max_step_time, min_step_time, 60.0);
  check_in_range(o, "step_time [s]", step_time, min_step_time, max_step_time);
}

WalkCommand WalkCommand::walk(double distance, double velocity) {
  WalkCommand c;
  c.kind = Kind::kWalk;
  c.distance = distance;
  c.velocity = velocity;
  return c;
}
WalkCommand WalkCommand::walk_steps(double distance, double step_length) {
  WalkCommand c;
  c.kind = Kind::kWalk;
  c.distance = distance;
  c.step_length = step_length;
  return c;
}
WalkCommand WalkCommand::turn(double angle) {
  WalkCommand c;
  c.kind = Kind::kTurn;
  c.angle = angle;
  return c;
}
WalkCommand WalkCommand::side(double distance) {
  WalkCommand c;
  c.kind = Kind::kSide;
  c.distance = distance;
  return c;
}
WalkCommand WalkCommand::stop() { return WalkCommand{}; }

StepPlanner::StepPlanner(const StepLimits& limits, FootPose left, FootPose right, Side first_swing)
    : limits_(limits), next_swing_(first_swing) {
  limits_.validate();
  for (const auto& [f, n] : {std::pair{left, "left"}, std::pair{right, "right"}}) {
    if (!std::isfinite(f.x) || !std::isfinite(f.y) || !std::isfinite(f.yaw)) {
      std::ostringstream s;
      s << "StepPlanner: the " << n << " foot must be finite, got (" << f.x << ", " << f.y << ", "
        << f.yaw << ")";
      fail(s.str());
    }
  }
  // The start must itself be a stance the limits allow: check it as a step of the left foot.
  Footstep as_step{Side::kLeft, left, limits_.step_height, limits_.step_time};
  check(limits_, as_step, right, "StepPlanner: the starting stance");
  feet_[index(Side::kLeft)] = left;
  feet_[index(Side::kRight)] = right;
  path_ = {0.5 * (left.x + right.x), 0.5 * (left.y + right.y),
           right.yaw + 0.5 * wrap_angle(left.yaw - right.yaw)};
}

void StepPlanner::check(const StepLimits& limits, const Footstep& step, const FootPose& stance,
                        const std::string& context) {
  const FootPose& t = step.target;
  for (const auto& [v, n] :
       {std::pair{t.x, "target x"}, std::pair{t.y, "target y"}, std::pair{t.yaw, "target yaw"}}) {
    if (!std::isfinite(v)) {
      std::ostringstream s;
      s << context << ": " << n << " must be finite, got " << v;
      fail(s.str());
    }
  }
  check_range(context, "step height", step.step_height, 0.0, limits.max_step_height, "m");
  check_range(context, "step time", step.step_time, limits.min_step_time, limits.max_step_time,
              "s");
  const double c = std::cos(stance.yaw), s = std::sin(stance.yaw);
  const double dx = c * (t.x - stance.x) + s * (t.y - stance.y);
  const double dy = -s * (t.x - stance.x) + c * (t.y - stance.y);
  const double width = step.swing == Side::kLeft ? dy : -dy;
  check_range(context, "step length (forward, in the stance foot's frame)", dx,
              -limits.max_backward_step, limits.max_step_length, "m");
  check_range(context, "step width (between the sole centres)", width, limits.min_step_width,
              limits.max_step_width, "m");
  check_range(context, "turn (yaw relative to the stance foot)", wrap_angle(t.yaw - stance.yaw),
              -limits.max_turn, limits.max_turn, "rad");
  const double gap = separation(foot_polygon(t, limits.foot_length, limits.foot_width),
                                foot_polygon(stance, limits.foot_length, limits.foot_width));
  if (gap < limits.min_foot_clearance - kSlack) {
    std::ostringstream m;
    m << context << ": the soles must be at least " << limits.min_foot_clearance << " m apart, got "
      << gap << " m";
    fail(m.str());
  }
}

void StepPlanner::add(const WalkCommand& cmd) {
  const char* names[] = {"walk", "turn", "side", "stop"};
  const std::string context = std::string("WalkCommand ") + names[static_cast<int>(cmd.kind)];
  Active a;
  a.command = cmd;
  a.height = cmd.step_height.value_or(limits_.step_height);
  a.time = cmd.step_time.value_or(limits_.step_time);
  check_range(context, "step height", a.height, 0.0, limits_.max_step_height, "m");
  check_range(context, "step time", a.time, limits_.min_step_time, limits_.max_step_time, "s");
  switch (cmd.kind) {
    case WalkCommand::Kind::kWalk: {
      check_range(context, "distance", cmd.distance, 0.0, 1e4, "m");
      check_range(context, "velocity", cmd.velocity, 0.0, 1e3, "m/s");
      check_range(context, "step length", cmd.step_length, 0.0, 1e3, "m");
      const double length = cmd.velocity > 0.0 ? cmd.velocity * a.time : cmd.step_length;
      if (!(length > 0.0)) {
        fail(context + ": expected a velocity or a step length > 0, got neither");
      }
      if (length > limits_.max_step_length + kSlack) {
        std::ostringstream s;
        s << context << ": step length must be at most " << limits_.max_step_length
          << " m (max_step_length), got " << length << " m";
        if (cmd.velocity > 0.0) {
          s << " (velocity " << cmd.velocity << " m/s x step time " << a.time << " s)";
        }
        fail(s.str());
      }
      a.steps = static_cast<int>(std::ceil(cmd.distance / length - 1e-9));
      a.delta = a.steps > 0 ? cmd.distance / a.steps : 0.0;
      break;
    }
    case WalkCommand::Kind::kTurn: {
      check_range(context, "angle", cmd.angle, -100.0, 100.0, "rad");
      const int pairs =
          limits_.max_turn > 0.0
              ? static_cast<int>(std::ceil(std::abs(cmd.angle) / limits_.max_turn - 1e-9))
              : 0;
      if (pairs == 0 && cmd.angle != 0.0) fail(context + ": max_turn is 0, cannot turn");
      a.steps = pairs > 0 ? 2 * pairs + 1 : 0;
      a.delta = pairs > 0 ? cmd.angle / pairs : 0.0;
      a.lead = cmd.angle >= 0.0 ? Side::kLeft : Side::kRight;
      break;
    }
    case WalkCommand::Kind::kSide: {
      check_range(context, "distance", cmd.distance, -1e3, 1e3, "m");
      const int pairs = limits_.max_lateral_step > 0.0
                            ? static_cast<int>(std::ceil(
                                  std::abs(cmd.distance) / limits_.max_lateral_step - 1e-9))
                            : 0;
      if (pairs == 0 && cmd.distance != 0.0)
        fail(context + ": max_lateral_step is 0, cannot side-step");
      a.steps = 2 * pairs;
      a.delta = pairs > 0 ? cmd.distance / pairs : 0.0;
      a.lead = cmd.distance >= 0.0 ? Side::kLeft : Side::kRight;
      break;
    }
    case WalkCommand::Kind::kStop:
      break;
  }
  a.total = a.steps;
  queue_.push_back(a);
}

Footstep StepPlanner::make(Side swing, double height, double time, double extra_width) const {
  return {swing, beside(path_, swing, limits_.nominal_step_width + 2.0 * extra_width), height,
          time};
}

std::optional<Footstep> StepPlanner::next() {
  while (true) {
    if (!active_) {
      if (queue_.empty()) return std::nullopt;
      active_ = queue_.front();
      queue_.pop_front();
    }
    Active& a = *active_;
    const WalkCommand::Kind kind = a.command.kind;
    std::optional<Footstep> step;
    if (kind != WalkCommand::Kind::kWalk && staggered_) {
      // The trailing foot closes beside P first.
      step = make(next_swing_, a.height, a.time);
      staggered_ = false;
    } else if (a.steps > 0 && kind == WalkCommand::Kind::kWalk) {
      path_.x += a.delta * std::cos(path_.yaw);
      path_.y += a.delta * std::sin(path_.yaw);
      step = make(next_swing_, a.height, a.time);
      staggered_ = true;
      --a.steps;
    } else if (a.steps > 0) {
      const int j = a.total - a.steps;  // index of this footstep within the command
      const bool turn = kind == WalkCommand::Kind::kTurn;
      const bool realign = turn && j == a.total - 1;  // the lead foot back to the nominal width
      const bool leading = realign || j % 2 == 0;
      if (leading && !realign) {
        if (turn) {
          path_.yaw = wrap_angle(path_.yaw + a.delta);
        } else {
          path_.x -= std::sin(path_.yaw) * a.delta;
          path_.y += std::cos(path_.yaw) * a.delta;
        }
      }
      // A turning lead foot swings its inner heel towards the stance foot: it lands wider by what
      // the heel corner moves inwards; the other foot closes at the nominal width, and after the
      // last pair the lead foot steps back to it.
      const double widen = leading && turn && !realign
                               ? 0.5 * limits_.foot_length * std::sin(std::abs(a.delta))
                               : 0.0;
      step = make(leading ? a.lead : other(a.lead), a.height, a.time, widen);
      --a.steps;
    }
    if (!step) {
      active_.reset();
      continue;
    }
    const Side swing = step->swing;
    std::ostringstream context;
    context << "StepPlanner: footstep " << count_ << " (" << name(swing) << ")";
    check(limits_, *step, feet_[index(other(swing))], context.str());
    feet_[index(swing)] = step->target;
    next_swing_ = other(swing);
    ++count_;
    if (a.steps == 0 && !(kind != WalkCommand::Kind::kWalk && staggered_)) active_.reset();
    return step;
  }
}

std::vector<Footstep> StepPlanner::plan(std::span<const WalkCommand> commands) {
  for (const WalkCommand& c : commands) add(c);
  add(WalkCommand::stop());
  std::vector<Footstep> out;
  while (auto s = next()) out.push_back(*s);
  return out;
}

}  // namespace hurdle::walking
