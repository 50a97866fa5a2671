#include "walking/walking_pattern.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>

#include "geometry/check.hpp"

namespace hurdle::walking {

namespace {

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument(what); }

// [s] after a rewind, the time over which each servo's preview fades from its old future input
// (the ZMP reference, or the three-mass error of the stage before) to the new one.
constexpr double kRewindBlendTime = 0.2;

int samples_of(double duration, double dt) { return static_cast<int>(std::lround(duration / dt)); }

// Rest-to-rest blend 0 -> 1 with zero slope and curvature at both ends.
double smooth(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
}

Vector6d foot_vector(const FootPose& f) {
  Vector6d w;
  w << f.x, f.y, 0.0, 0.0, 0.0, f.yaw;
  return w;
}

Eigen::Matrix3d rotation(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// Angular velocity and acceleration in W of R = Rz(yaw) Ry(pitch) Rx(roll) from the angle rates.
void angular_rates(const Eigen::Vector3d& rpy, const Eigen::Vector3d& d, const Eigen::Vector3d& dd,
                   Eigen::Vector3d* omega, Eigen::Vector3d* alpha) {
  const Eigen::Vector3d ez0 = Eigen::Vector3d::UnitZ();
  if (d.x() == 0.0 && d.y() == 0.0 && (!alpha || (dd.x() == 0.0 && dd.y() == 0.0))) {
    // Only the yaw moves (feet flat on the floor): exact without trigonometry.
    *omega = d.z() * ez0;
    if (alpha) *alpha = dd.z() * ez0;
    return;
  }
  const double cy = std::cos(rpy.z()), sy = std::sin(rpy.z());
  const double cp = std::cos(rpy.y()), sp = std::sin(rpy.y());
  const Eigen::Vector3d ez = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d a2(-sy, cy, 0.0);           // Rz e_y
  const Eigen::Vector3d a3(cy * cp, sy * cp, -sp);  // Rz Ry e_x
  *omega = d.z() * ez + d.y() * a2 + d.x() * a3;
  if (alpha) {
    const Eigen::Vector3d w_zy = d.z() * ez + d.y() * a2;
    *alpha = dd.z() * ez + dd.y() * a2 + d.y() * (d.z() * ez).cross(a2) + dd.x() * a3 +
             d.x() * w_zy.cross(a3);
  }
}

}  // namespace

void WalkingOptions::validate() const {
  using geometry::check_in_range;
  const char* o = "WalkingOptions";
  check_in_range(o, "sample_time [s]", sample_time, 1e-4, 0.1);
  check_in_range(o, "com_height [m]", com_height, 0.1, 5.0);
  check_in_range(o, "gravity [m/s^2]", gravity, 0.1, 100.0);
  check_in_range(o, "preview_horizon [s]", preview_horizon, 10 * sample_time, 10.0);
  check_in_range(o, "double_support_time [s]", double_support_time, 2 * sample_time, 5.0);
  check_in_range(o, "start_hold_time [s] (at least preview_horizon)", start_hold_time,
                 preview_horizon, 60.0);
  check_in_range(o, "start_shift_time [s]", start_shift_time, 2 * sample_time, 60.0);
  check_in_range(o, "end_time [s]", end_time, 0.0, 60.0);
  check_in_range(o, "foot_length [m]", foot_length, 0.01, 1.0);
  check_in_range(o, "long_step_zmp_shift [m] (at most a third of foot_length)",
                 long_step_zmp_shift, 0.0, foot_length / 3.0);
  check_in_range(o, "long_step_begin [m]", long_step_begin, 0.0, 2.0);
  check_in_range(o, "long_step_full [m] (above long_step_begin)", long_step_full,
                 long_step_begin + 1e-3, 3.0);
  check_in_range(o, "foot_width [m]", foot_width, 0.01, 1.0);
  check_in_range(o, "torso_mass [kg]", torso_mass, 1e-3, 1e4);
  check_in_range(o, "leg_mass [kg]", leg_mass, 0.0, 1e4);
  check_in_range(o, "leg_follow", leg_follow, 0.0, 1.0);
  for (int i = 0; i < 3; ++i) {
    const char* n[] = {"p_FLeg.x [m]", "p_FLeg.y [m]", "p_FLeg.z [m]"};
    check_in_range(o, n[i], p_FLeg(i), i == 2 ? 0.0 : -1.0, i == 2 ? com_height : 1.0);
  }
  if (correction_passes < 1 || correction_passes > 4) {
    throw std::invalid_argument("WalkingOptions: correction_passes must be in [1, 4], got " +
                                std::to_string(correction_passes));
  }
  swing_shape.validate();
  check_in_range(o, "cart_height() [m] (torso point height from the masses)", cart_height(), 0.05,
                 10.0);
}

double WalkingOptions::cart_height() const {
  const double M = torso_mass + 2.0 * leg_mass;
  const double torso_z = (M * com_height - 2.0 * leg_mass * p_FLeg.z()) / torso_mass;
  // With legs following the CoM by leg_follow, the fraction f of the mass at the legs' height
  // accelerates with it too: the height whose cart-table ZMP the three-mass ZMP follows.
  const double f = 2.0 * leg_mass * leg_follow / M;
  return torso_z * (1.0 - f) + f * p_FLeg.z();
}

namespace {
PreviewOptions preview_options(const WalkingOptions& o) {
  o.validate();
  PreviewOptions p;
  p.sample_time = o.sample_time;
  p.height = o.cart_height();
  p.gravity = o.gravity;
  p.q_error = o.q_error;
  p.q_state = o.q_state;
  p.r_input = o.r_input;
  p.horizon = o.preview_horizon;
  return p;
}
}  // namespace

WalkingPatternGenerator::WalkingPatternGenerator(const WalkingOptions& options)
    : options_(options),
      gains_(preview_gains(preview_options(options))),
      n_preview_(static_cast<int>(gains_.Gd.size())) {
  for (int s = 0; s <= options_.correction_passes; ++s) stages_.emplace_back(gains_);
  reset({0.0, 0.09, 0.0}, {0.0, -0.09, 0.0});
}

void WalkingPatternGenerator::reset(const FootPose& left, const FootPose& right,
                                    int expected_steps) {
  for (const FootPose& f : {left, right}) {
    if (!std::isfinite(f.x) || !std::isfinite(f.y) || !std::isfinite(f.yaw)) {
      std::ostringstream s;
      s << "WalkingPatternGenerator::reset: feet must be finite, got (" << f.x << ", " << f.y
        << ", " << f.yaw << ")";
      fail(s.str());
    }
  }
  if (expected_steps < 0 || expected_steps > 100000) {
    fail("WalkingPatternGenerator::reset: expected_steps must be in [0, 100000], got " +
         std::to_string(expected_steps));
  }
  feet_end_ = {left, right};
  midpoint0_ = Eigen::Vector2d(0.5 * (left.x + right.x), 0.5 * (left.y + right.y));
  hip_half_width_ = 0.5 * std::hypot(left.x - right.x, left.y - right.y);
  steps_.clear();
  swings_.clear();
  phases_.clear();
  finished_ = false;
  planned_phases_ = 0;
  ref_x_.clear();
  ref_y_.clear();
  out_.clear();

  const double dt = options_.sample_time;
  const std::size_t samples = samples_of(options_.start_hold_time + options_.start_shift_time +
                                             options_.end_time + 1.5 * expected_steps,
                                         dt) +
                              (passes() + 2) * n_preview_ + 16;
  steps_.reserve(expected_steps);
  swings_.reserve(expected_steps);
  phases_.reserve(expected_steps + 2);
  ref_x_.reserve(samples);
  ref_y_.reserve(samples);
  out_.reserve(samples);
  for (std::size_t s = 0; s < stages_.size(); ++s) {
    Stage& st = stages_[s];
    for (auto* v : {&st.err_x, &st.err_y}) {
      v->clear();
      v->reserve(samples);
    }
    st.state.clear();
    st.state.reserve(samples);
    st.sums.clear();
    st.sums.reserve(samples);
    st.own.clear();
    if (s > 0) st.own.reserve(samples);
    st.zmp3.clear();
    st.zmp3.reserve(samples);
    st.servo.reset(s == 0 ? midpoint0_ : Eigen::Vector2d::Zero());
  }
  stages_[0].state.push_back(stages_[0].servo.state());
  stages_[0].sums.push_back(stages_[0].servo.error_sum());
  begun_steps_ = 0;
  blend_begin_ = -1;
  blend_samples_ = 0;
}

void WalkingPatternGenerator::add_footstep(const Footstep& step) {
  const std::string context =
      "WalkingPatternGenerator::add_footstep: footstep " + std::to_string(steps_.size());
  if (finished_) throw std::logic_error(context + ": the walk is finished");
  const FootPose& t = step.target;
  if (!std::isfinite(t.x) || !std::isfinite(t.y) || !std::isfinite(t.yaw)) {
    std::ostringstream s;
    s << context << ": target must be finite, got (" << t.x << ", " << t.y << ", " << t.yaw << ")";
    fail(s.str());
  }
  if (step.swing != Side::kLeft && step.swing != Side::kRight) fail(context + ": unknown side");
  geometry::check_in_range(context.c_str(), "step_height [m]", step.step_height, 0.0, 1.0);
  const double dt = options_.sample_time;
  geometry::check_in_range(context.c_str(), "step_time [s]", step.step_time,
                           options_.double_support_time + 10 * dt, 60.0);
  Footstep s = step;
  const FootPose from = feet_end_[index(step.swing)];
  // A continuous yaw: the target's yaw the shorter way from the lift-off yaw.
  s.target.yaw = from.yaw + std::remainder(t.yaw - from.yaw, 2.0 * std::numbers::pi);
  const int n_step = samples_of(s.step_time, dt);
  const int n_ds = samples_of(options_.double_support_time, dt);
  const double swing_time = (n_step - n_ds) * dt;
  swings_.emplace_back(make_swing_points(foot_vector(from), foot_vector(s.target), s.step_height,
                                         swing_time, options_.swing_shape));
  steps_.push_back(s);
  feet_end_[index(s.swing)] = s.target;
  append_phases();
}

void WalkingPatternGenerator::finish() {
  finished_ = true;
  append_phases();
}

bool WalkingPatternGenerator::append_phases() {
  const double dt = options_.sample_time;
  const int n_steps = static_cast<int>(steps_.size());
  bool added = false;
  auto center = [](const FootPose& f) { return Eigen::Vector2d(f.x, f.y); };
  auto midpoint = [&](const std::array<FootPose, 2>& f) {
    return Eigen::Vector2d(0.5 * (f[0].x + f[1].x), 0.5 * (f[0].y + f[1].y));
  };
  // How far the ZMP reference moves along the stance sole during a single support
  // (WalkingOptions::long_step_zmp_shift), as a vector along the sole: towards the toe by how
  // far the target lies ahead of the stance sole, towards the heel by how far behind it the
  // swing foot lifts off (the trailing leg of a step over an obstacle).
  auto sole_shift = [&](const FootPose& stance, const FootPose& other, double ahead) {
    const Eigen::Vector2d u(std::cos(stance.yaw), std::sin(stance.yaw));
    const double advance = ahead * (center(other) - center(stance)).dot(u);
    const double s = std::clamp((advance - options_.long_step_begin) /
                                    (options_.long_step_full - options_.long_step_begin),
                                0.0, 1.0);
    return Eigen::Vector2d(s * options_.long_step_zmp_shift * u);
  };
  // Where the single support of a step from `lift_off` over `stance` to `target` starts.
  auto swing_start = [&](const FootPose& stance, const FootPose& lift_off) {
    return Eigen::Vector2d(center(stance) - sole_shift(stance, lift_off, -1.0));
  };
  while (true) {
    const int np = static_cast<int>(phases_.size());
    Phase ph;
    if (np == 0) {
      if (n_steps == 0 && !finished_) break;
      ph.begin = 0;
      ph.ramp_begin = samples_of(options_.start_hold_time, dt);
      ph.end = ph.ramp_begin + samples_of(options_.start_shift_time, dt);
      ph.swing_end = 0;
      ph.step = -1;
      const std::array<FootPose, 2> feet = starting_feet();
      ph.feet = feet;
      ph.zmp_from = midpoint(feet);
      if (n_steps > 0) {
        ph.stance = other(steps_[0].swing);
        ph.zmp_to = swing_start(feet[index(ph.stance)], feet[index(steps_[0].swing)]);
      } else {
        ph.stance = Side::kLeft;
        ph.zmp_to = ph.zmp_from;
      }
      ph.support_next = ph.stance;
    } else if (np - 1 < n_steps) {
      const int i = np - 1;
      if (!(i + 1 < n_steps || finished_)) break;
      const Phase& prev = phases_.back();
      ph.begin = prev.end;
      ph.step = i;
      ph.feet = prev.feet;
      if (prev.step >= 0) ph.feet[index(steps_[prev.step].swing)] = steps_[prev.step].target;
      const Footstep& s = steps_[i];
      ph.end = ph.begin + samples_of(s.step_time, dt);
      ph.swing_end = ph.end - samples_of(options_.double_support_time, dt);
      ph.ramp_begin = ph.swing_end;
      ph.stance = other(s.swing);
      std::array<FootPose, 2> after = ph.feet;
      after[index(s.swing)] = s.target;
      const FootPose& stance = ph.feet[index(ph.stance)];
      ph.zmp_swing_from = swing_start(stance, ph.feet[index(s.swing)]);
      ph.zmp_from = center(stance) + sole_shift(stance, s.target, 1.0);
      if (i + 1 < n_steps) {
        ph.support_next = other(steps_[i + 1].swing);
        ph.zmp_to = swing_start(after[index(ph.support_next)], after[index(steps_[i + 1].swing)]);
      } else {
        ph.support_next = s.swing;  // the foot that landed last
        ph.zmp_to = midpoint(after);
      }
    } else if (np - 1 == n_steps && finished_) {
      const Phase& prev = phases_.back();
      ph.begin = prev.end;
      ph.end = ph.begin + samples_of(options_.end_time, dt);
      ph.swing_end = ph.begin;
      ph.ramp_begin = ph.begin;
      ph.step = n_steps;
      ph.feet = prev.feet;
      if (prev.step >= 0) ph.feet[index(steps_[prev.step].swing)] = steps_[prev.step].target;
      ph.stance = prev.support_next;
      ph.support_next = ph.stance;
      ph.zmp_from = ph.zmp_to = midpoint(ph.feet);
    } else {
      break;
    }
    phases_.push_back(ph);
    write_reference(ph);
    added = true;
    if (ph.step == n_steps && finished_) {
      // Beyond the end the reference holds: pad (passes + 1) horizons for the previews.
      for (int k = 0; k < (passes() + 1) * n_preview_ + 2; ++k) {
        ref_x_.push_back(ph.zmp_to.x());
        ref_y_.push_back(ph.zmp_to.y());
      }
      break;
    }
  }
  return added;
}

void WalkingPatternGenerator::write_reference(const Phase& ph) {
  const int ramp_begin = ph.ramp_begin;
  const int n_ramp = ph.end - ramp_begin;
  const int n_swing = ph.swing_end - ph.begin;
  // After a rewind inside this phase the reference before the rewind's sample stays as it was.
  for (int k = std::max<int>(ph.begin, static_cast<int>(ref_x_.size())); k < ph.end; ++k) {
    Eigen::Vector2d z;
    if (k < ph.swing_end) {  // single support: along the stance sole (long steps only)
      const double s = smooth(double(k - ph.begin + 1) / n_swing);
      z = ph.zmp_swing_from + s * (ph.zmp_from - ph.zmp_swing_from);
    } else {
      const double s =
          k < ramp_begin || n_ramp == 0 ? 0.0 : smooth(double(k - ramp_begin + 1) / n_ramp);
      z = ph.zmp_from + s * (ph.zmp_to - ph.zmp_from);
    }
    ref_x_.push_back(z.x());
    ref_y_.push_back(z.y());
  }
}

int WalkingPatternGenerator::phase_of(int k) const {
  auto it = std::upper_bound(phases_.begin(), phases_.end(), k,
                             [](int k, const Phase& p) { return k < p.begin; });
  return static_cast<int>(it - phases_.begin()) - 1;
}

void WalkingPatternGenerator::feet_at(int k, std::array<FootState, 2>* feet) const {
  int p = phase_of(k);
  if (p < 0) p = 0;
  const Phase& ph = phases_[std::min<std::size_t>(p, phases_.size() - 1)];
  for (int f = 0; f < 2; ++f) {
    (*feet)[f].w = foot_vector(ph.feet[f]);
    (*feet)[f].dw.setZero();
    (*feet)[f].ddw.setZero();
  }
  if (ph.step >= 0 && ph.step < static_cast<int>(steps_.size())) {
    const int sw = index(steps_[ph.step].swing);
    if (k >= ph.end) {
      (*feet)[sw].w = foot_vector(steps_[ph.step].target);
    } else if (k < ph.swing_end) {
      FootState& f = (*feet)[sw];
      swings_[ph.step].evaluate((k - ph.begin) * options_.sample_time, &f.w, &f.dw, &f.ddw);
    } else {
      (*feet)[sw].w = foot_vector(steps_[ph.step].target);
    }
  }
}

Eigen::Vector2d WalkingPatternGenerator::three_mass_zmp(
    const Eigen::Vector2d& c, const Eigen::Vector2d& ddc,
    const std::array<FootState, 2>& feet) const {
  const WalkingOptions& o = options_;
  const double ml = o.leg_mass, mt = o.torso_mass, M = mt + 2.0 * ml, g = o.gravity;
  Eigen::Vector3d l[2], ddl[2];
  if (o.leg_follow > 0.0) {
    const double k = o.leg_follow;
    // The stance width the hips sit over: the feet's lateral offset from the CoM when standing.
    for (int f = 0; f < 2; ++f) {
      const double yaw = feet[f].w(5);
      const Eigen::Vector2d side(-std::sin(yaw), std::cos(yaw));
      const Eigen::Vector2d hip = c + (f == 0 ? 1.0 : -1.0) * hip_half_width_ * side;
      const Eigen::Vector2d r = Eigen::Rotation2Dd(yaw) * o.p_FLeg.head<2>();
      const Eigen::Vector2d foot = feet[f].w.head<2>() + r;
      l[f].head<2>() = foot + k * (hip - foot);
      l[f].z() = o.p_FLeg.z() + (1.0 - k) * feet[f].w(2);
      ddl[f].head<2>() = (1.0 - k) * feet[f].ddw.head<2>() + k * ddc;
      ddl[f].z() = (1.0 - k) * feet[f].ddw(2);
    }
  }
  for (int f = 0; f < 2 && o.leg_follow == 0.0; ++f) {
    const Eigen::Vector3d rpy = feet[f].w.tail<3>();
    // A vertical offset turned by yaw alone stays put (the usual flat foot): skip the rotation.
    const bool vertical =
        rpy.x() == 0.0 && rpy.y() == 0.0 && o.p_FLeg.x() == 0.0 && o.p_FLeg.y() == 0.0;
    const Eigen::Vector3d r = vertical ? o.p_FLeg : Eigen::Vector3d(rotation(rpy) * o.p_FLeg);
    Eigen::Vector3d omega, alpha;
    angular_rates(rpy, feet[f].dw.tail<3>(), feet[f].ddw.tail<3>(), &omega, &alpha);
    l[f] = feet[f].w.head<3>() + r;
    ddl[f] = feet[f].ddw.head<3>() + alpha.cross(r) + omega.cross(omega.cross(r));
  }
  // The torso point keeps the whole CoM on (c, com_height).
  const Eigen::Vector3d C(c.x(), c.y(), o.com_height), ddC(ddc.x(), ddc.y(), 0.0);
  const Eigen::Vector3d t = (M * C - ml * (l[0] + l[1])) / mt;
  const Eigen::Vector3d ddt = (M * ddC - ml * (ddl[0] + ddl[1])) / mt;
  // ZMP of point masses: sum m (x (z'' + g) - z x'') / sum m (z'' + g).
  Eigen::Vector2d num = mt * (t.head<2>() * (ddt.z() + g) - t.z() * ddt.head<2>());
  double den = mt * (ddt.z() + g);
  for (int f = 0; f < 2; ++f) {
    num += ml * (l[f].head<2>() * (ddl[f].z() + g) - l[f].z() * ddl[f].head<2>());
    den += ml * (ddl[f].z() + g);
  }
  return num / den;
}

int WalkingPatternGenerator::passes() const {
  return options_.three_mass_correction ? options_.correction_passes : 0;
}

void WalkingPatternGenerator::compute_error(Stage& stage, int k) {
  std::array<FootState, 2> feet;
  feet_at(k, &feet);
  const auto& x = stage.state[k];
  const Eigen::Vector2d z3 = three_mass_zmp(x.row(0).transpose(), x.row(2).transpose(), feet);
  // Over the first horizon the robot stands (legs at rest: the three-mass ZMP is the cart-table
  // one, a few mm of anticipation error); left out, so that a correction servo, starting at rest,
  // sees the error enter its preview window gradually instead of all at once (a jerk at t = 0).
  const bool standing = k < n_preview_;
  const double ex = standing ? 0.0 : ref_x_[k] - z3.x();
  const double ey = standing ? 0.0 : ref_y_[k] - z3.y();
  if (k < static_cast<int>(stage.err_x.size())) {
    stage.err_x[k] = ex;
    stage.err_y[k] = ey;
    stage.zmp3[k] = z3;
  } else {
    stage.err_x.push_back(ex);
    stage.err_y.push_back(ey);
    stage.zmp3.push_back(z3);
  }
}

std::span<const TaskSample> WalkingPatternGenerator::plan_step() {
  if (planned_phases_ >= static_cast<int>(phases_.size())) return {};
  const Phase& ph = phases_[planned_phases_];
  const int N = n_preview_, P = passes();
  if (static_cast<int>(ref_x_.size()) < ph.end + (P + 1) * N + 2) return {};

  // Stage 0, the cart-table CoM, P horizons past the phase; stage s, s horizons behind it. Each
  // stage's three-mass ZMP error feeds the next one's preview.
  for (int s = 0; s <= P; ++s) {
    Stage& st = stages_[s];
    const int last = ph.end + (P - s) * N;
    while (static_cast<int>(st.state.size()) <= last) {
      if (s == 0) {
        const int k = static_cast<int>(st.state.size()) - 1;
        step_servo(0, k, ref_x_, ref_y_);
        st.state.push_back(st.servo.state());
        st.sums.push_back(st.servo.error_sum());
      } else {
        const int k = static_cast<int>(st.state.size());
        const Stage& prev = stages_[s - 1];
        st.state.push_back(prev.state[k] + st.servo.state());
        st.sums.push_back(st.servo.error_sum());
        st.own.push_back(st.servo.state());
        step_servo(s, k, prev.err_x, prev.err_y);
      }
    }
    while (static_cast<int>(st.err_x.size()) <= last) {
      compute_error(st, static_cast<int>(st.err_x.size()));
    }
  }

  // The samples.
  const std::size_t first = out_.size();
  const Stage& final_stage = stages_[P];
  const double dt = options_.sample_time;
  std::array<FootState, 2> feet;
  // After a rewind the phase it cut is planned again from the rewind's sample on.
  for (int k = std::max<int>(ph.begin, static_cast<int>(out_.size())); k < ph.end; ++k) {
    const Eigen::Matrix<double, 3, 2>& x = final_stage.state[k];
    feet_at(k, &feet);
    TaskSample s;
    s.t = k * dt;
    s.p_WCm = Eigen::Vector3d(x(0, 0), x(0, 1), options_.com_height);
    s.v_WCm = Eigen::Vector3d(x(1, 0), x(1, 1), 0.0);
    for (int f = 0; f < 2; ++f) {
      s.p_WF[f] = feet[f].w.head<3>();
      s.v_WF[f] = feet[f].dw.head<3>();
      s.rpy_WF[f] = feet[f].w.tail<3>();
      angular_rates(s.rpy_WF[f], feet[f].dw.tail<3>(), feet[f].ddw.tail<3>(), &s.w_WF[f], nullptr);
    }
    s.zmp_ref = Eigen::Vector2d(ref_x_[k], ref_y_[k]);
    s.zmp = final_stage.zmp3[k];
    s.zmp_uncorrected = stages_[0].zmp3[k];
    s.step = ph.step;
    s.double_support = !(ph.step >= 0 && k < ph.swing_end);
    if (!s.double_support) {
      s.swing_phase = double(k - ph.begin) / double(ph.swing_end - ph.begin);
      s.swing_time_left = (ph.swing_end - k) * dt;
    }
    s.stance = s.double_support ? ph.support_next : ph.stance;
    out_.push_back(s);
  }
  ++planned_phases_;
  return {out_.data() + first, out_.size() - first};
}

std::array<FootPose, 2> WalkingPatternGenerator::starting_feet() const {
  // feet_end_ walked back through the queued footsteps to where reset() put the feet.
  std::array<FootPose, 2> feet = feet_end_;
  for (int i = static_cast<int>(steps_.size()) - 1; i >= 0; --i) {
    const SwingSupportPoints& p = swings_[i].points();
    feet[index(steps_[i].swing)] = {p.w.front()(0), p.w.front()(1), p.w.front()(5)};
  }
  return feet;
}

int WalkingPatternGenerator::first_unstarted_step(int sample) const {
  // Phase p + 1 is footstep p's; the phase under way at `sample` (or starting at it) is
  // footstep p - 1's. After a rewind whose cut phase is not appended again yet, that phase's
  // footstep stays begun.
  if (phases_.empty()) return begun_steps_;
  return std::max({0, phase_of(sample), begun_steps_});
}

void WalkingPatternGenerator::rewind(int first_step, int sample) {
  const int n_out = static_cast<int>(out_.size());
  const int n_steps = static_cast<int>(steps_.size());
  const std::string context = "WalkingPatternGenerator::rewind";
  if (sample < 0 || sample > n_out) {
    fail(context + ": sample must be in [0, " + std::to_string(n_out) +
         "] (the samples planned), got " + std::to_string(sample));
  }
  const int p = first_unstarted_step(sample);
  if (first_step < p || first_step > n_steps) {
    fail(context + ": footstep must be in [" + std::to_string(p) + ", " +
         std::to_string(n_steps) + "] (not begun before sample " + std::to_string(sample) +
         "), got " + std::to_string(first_step));
  }
  const std::array<FootPose, 2> feet = starting_feet();
  if (n_out == 0) {
    // Nothing planned yet: the same start without the dropped footsteps.
    std::vector<Footstep> kept(steps_.begin(), steps_.begin() + first_step);
    std::vector<SwingTrajectory> kept_swings(swings_.begin(), swings_.begin() + first_step);
    const int capacity = static_cast<int>(steps_.capacity());
    reset(feet[0], feet[1], capacity);
    for (std::size_t i = 0; i < kept.size(); ++i) {
      add_footstep(kept[i]);
      swings_[i] = kept_swings[i];
    }
    return;
  }
  // The footsteps and the feet after the kept ones.
  feet_end_ = feet;
  steps_.resize(first_step);
  swings_.erase(swings_.begin() + first_step, swings_.end());
  for (const Footstep& s : steps_) feet_end_[index(s.swing)] = s.target;
  finished_ = false;
  if (p >= static_cast<int>(phases_.size())) {
    // Rewound here already and the cut phase not appended again (sample is then the same, as
    // nothing was planned since): the servos, the reference and the fade stand.
    return;
  }
  // The servos do not learn of the new future all at once: a future input changed inside a
  // preview window would jump the servo's jerk (the preview gains are large at short range,
  // R = 1e-6) and push the planned motion's ZMP out of the sole for a few cycles (3.7 cm past
  // its edge on a rewind 0.9 s before a changed foothold). Each window fades from the old input
  // to the new one.
  // Within an earlier rewind's fade the servos previewed a mix of its old and new inputs: that
  // mix, as it stood at `sample`, is what fades out now.
  const bool fading = sample >= blend_begin_ && sample < blend_begin_ + blend_samples_;
  const double a = fading ? 1.0 - smooth(double(sample - blend_begin_ + 1) / blend_samples_) : 0.0;
  old_input_.resize(stages_.size());
  for (int s = 0; s <= passes(); ++s) {
    for (int axis = 0; axis < 2; ++axis) {
      const std::vector<double>& in =
          s == 0 ? (axis == 0 ? ref_x_ : ref_y_)
                 : (axis == 0 ? stages_[s - 1].err_x : stages_[s - 1].err_y);
      std::vector<double>& old = old_input_[s][axis];
      std::vector<double> mix(in.begin() + std::min<std::size_t>(sample, in.size()), in.end());
      if (fading) {
        for (std::size_t j = 0; j < mix.size(); ++j) {
          const std::size_t i = sample + j - blend_begin_;  // the earlier fade's old input's index
          if (i < old.size()) mix[j] += a * (old[i] - mix[j]);
        }
      }
      old = std::move(mix);
    }
  }
  blend_begin_ = sample;
  blend_samples_ = std::min(n_preview_, samples_of(kRewindBlendTime, options_.sample_time));
  window_x_.resize(n_preview_);
  window_y_.resize(n_preview_);
  phases_.resize(p);
  planned_phases_ = p;
  begun_steps_ = p;
  // The phase under way is appended again (its end ramps towards the next footstep, which may
  // differ now), its reference written from `sample` on.
  ref_x_.resize(sample);
  ref_y_.resize(sample);
  // Each servo back to its state at `sample`: stage 0's state vector holds sample k's state
  // once the servo stands at k; a correction stage's before its servo steps from k.
  for (int s = 0; s <= passes(); ++s) {
    Stage& st = stages_[s];
    if (s == 0) {
      st.state.resize(sample + 1);
      st.sums.resize(sample + 1);
      st.servo.restore(st.state[sample], st.sums[sample]);
    } else {
      st.servo.restore(st.own[sample], st.sums[sample]);
      st.state.resize(sample);
      st.sums.resize(sample);
      st.own.resize(sample);
    }
    st.err_x.resize(sample);
    st.err_y.resize(sample);
    st.zmp3.resize(sample);
  }
  out_.resize(sample);
  append_phases();
}

void WalkingPatternGenerator::step_servo(int s, int k, const std::vector<double>& in_x,
                                         const std::vector<double>& in_y) {
  PreviewController& servo = stages_[s].servo;
  if (k < blend_begin_ || k >= blend_begin_ + blend_samples_) {
    servo.step({in_x[k], in_y[k]}, &in_x[k + 1], &in_y[k + 1]);
    return;
  }
  // Fading in a rewind's new future (see rewind()).
  const double a = 1.0 - smooth(double(k - blend_begin_ + 1) / blend_samples_);
  const auto& old = old_input_[s];
  const auto at = [&](int axis, int i) {
    const std::vector<double>& now = axis == 0 ? in_x : in_y;
    const int j = i - blend_begin_;
    return j < static_cast<int>(old[axis].size()) ? now[i] + a * (old[axis][j] - now[i]) : now[i];
  };
  for (int j = 0; j < n_preview_; ++j) {
    window_x_[j] = at(0, k + 1 + j);
    window_y_[j] = at(1, k + 1 + j);
  }
  servo.step({at(0, k), at(1, k)}, window_x_.data(), window_y_.data());
}

bool WalkingPatternGenerator::done() const {
  return finished_ && !phases_.empty() && phases_.back().step == static_cast<int>(steps_.size()) &&
         planned_phases_ == static_cast<int>(phases_.size());
}

const SwingSupportPoints& WalkingPatternGenerator::swing_points(int step) const {
  if (step < 0 || step >= static_cast<int>(swings_.size())) {
    throw std::out_of_range("WalkingPatternGenerator::swing_points: step must be in [0, " +
                            std::to_string(swings_.size()) + "), got " + std::to_string(step));
  }
  return swings_[step].points();
}

void WalkingPatternGenerator::set_swing_points(int step, SwingSupportPoints points) {
  const SwingSupportPoints& old = swing_points(step);
  const std::string context =
      "WalkingPatternGenerator::set_swing_points: step " + std::to_string(step);
  if (planned_phases_ > step + 1 || step < begun_steps_) {
    throw std::logic_error(context + " is already planned");
  }
  if (points.s.empty() || points.w.size() != points.s.size()) {
    fail(context + ": expected as many poses as times, at least 2");
  }
  if (std::abs(points.duration - old.duration) > 1e-9 ||
      !points.w.front().isApprox(old.w.front(), 1e-12) ||
      (points.w.back() - old.w.back()).cwiseAbs().maxCoeff() > 1e-9) {
    std::ostringstream s;
    s << context << ": the duration (" << old.duration << " s), lift-off ["
      << old.w.front().transpose() << "] and touch-down [" << old.w.back().transpose()
      << "] must stay, got " << points.duration << " s, [" << points.w.front().transpose() << "], ["
      << points.w.back().transpose() << "]";
    fail(s.str());
  }
  swings_[step] = SwingTrajectory(std::move(points));
  // Refresh the three-mass error already computed over this swing.
  if (step + 1 < static_cast<int>(phases_.size())) {
    const Phase& ph = phases_[step + 1];
    for (Stage& st : stages_) {
      const int last = std::min<int>(ph.swing_end, static_cast<int>(st.err_x.size()));
      for (int k = ph.begin; k < last; ++k) compute_error(st, k);
    }
  }
}

Eigen::Vector2d WalkingPatternGenerator::cart_zmp(int k) const {
  return (gains_.C * stages_[0].state.at(k)).transpose();
}

ConvexPolygon WalkingPatternGenerator::support_polygon(const TaskSample& s) const {
  auto foot = [&](int f) {
    return foot_polygon({s.p_WF[f].x(), s.p_WF[f].y(), s.rpy_WF[f].z()}, options_.foot_length,
                        options_.foot_width);
  };
  if (!s.double_support) return foot(index(s.stance));
  return convex_hull(foot(0), foot(1));
}

}  // namespace hurdle::walking
