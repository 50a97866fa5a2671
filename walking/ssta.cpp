#include "walking/ssta.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "geometry/check.hpp"

namespace hurdle::walking {

namespace {

// An obstacle group's footprint as an axis-aligned rectangle of W and its top: the extent of
// its SSVs along the walk (x) and across it (y). The paper's SSTA decides on the obstacle's
// bounding box computed from its SSVs; the walk runs along x, so the box that matters is the
// one aligned with it. The corners of the SSVs' least-area turned box overshoot that extent
// wherever the box is turned against the walk: for a model of several SSVs (a perceived
// obstacle's slab or set) the least-area box may take any yaw, and the corners of a square
// footprint turned 45 degrees span 41 % more.
struct Footprint {
  double x0, x1, y0, y1, top;
  std::vector<geometry::ObstacleId> ids;
  std::vector<geometry::Ssv> ssvs;
};

Footprint footprint(std::span<const geometry::Ssv> ssvs) {
  const geometry::AxisAlignedBox b = geometry::axis_aligned_box(ssvs);
  return {b.min.x(), b.max.x(), b.min.y(), b.max.y(), b.max.z(), {}, {}};
}

// The highest point of the SSVs over the lane y0 <= y <= y1 of W (the floor, 0, if none
// reaches it). The cores are sampled at most 1 cm apart along each segment and on a grid over
// each triangle (at most 100 pieces per edge), so the result is at most a few millimetres low.
double highest_over_lane(const std::vector<geometry::Ssv>& ssvs, double y0, double y1) {
  constexpr double kSpacing = 0.01;  // [m]
  const auto pieces = [](double length) {
    return std::clamp(static_cast<int>(std::ceil(length / kSpacing)), 1, 100);
  };
  double top = 0.0;
  const auto at = [&](const Eigen::Vector3d& c, double r) {
    const double dy = std::max({0.0, y0 - c.y(), c.y() - y1});
    if (dy < r) top = std::max(top, c.z() + std::sqrt(r * r - dy * dy));
  };
  for (const geometry::Ssv& v : ssvs) {
    const auto& p = v.vertices();
    const double r = v.radius();
    switch (v.type()) {
      case geometry::SsvType::kPoint:
        at(p[0], r);
        break;
      case geometry::SsvType::kLine: {
        const int n = pieces((p[1] - p[0]).norm());
        for (int k = 0; k <= n; ++k) at(p[0] + (p[1] - p[0]) * (double(k) / n), r);
        break;
      }
      case geometry::SsvType::kTriangle: {
        const int n = pieces(std::max({(p[1] - p[0]).norm(), (p[2] - p[0]).norm(),
                                       (p[2] - p[1]).norm()}));
        const Eigen::Vector3d e1 = (p[1] - p[0]) / n, e2 = (p[2] - p[0]) / n;
        for (int a = 0; a <= n; ++a) {
          const Eigen::Vector3d row = p[0] + e1 * a;
          for (int b = 0; b <= n - a; ++b) at(row + e2 * b, r);
        }
        break;
      }
    }
  }
  return top;
}

std::string metres(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v << " m";
  return s.str();
}

}  // namespace

const char* to_string(ObstacleDecision d) {
  switch (d) {
    case ObstacleDecision::kNotInPath:
      return "not_in_path";
    case ObstacleDecision::kStepBeside:
      return "step_beside";
    case ObstacleDecision::kOvercome:
      return "overcome";
    case ObstacleDecision::kTooLarge:
      return "too_large";
  }
  return "?";
}

const char* to_string(SwingMode m) {
  switch (m) {
    case SwingMode::kNone:
      return "none";
    case SwingMode::kOver:
      return "over";
    case SwingMode::kAround:
      return "around";
  }
  return "?";
}

void SstaOptions::validate() const {
  using geometry::check_in_range;
  const char* o = "SstaOptions";
  check_in_range(o, "safety_margin [m]", safety_margin, 0.0, 0.5);
  check_in_range(o, "lateral_margin [m]", lateral_margin, 0.0, 0.5);
  check_in_range(o, "over_clearance [m]", over_clearance, 0.0, 0.5);
  check_in_range(o, "max_over_height [m]", max_over_height, 0.0, 1.0);
  check_in_range(o, "max_around_shift [m]", max_around_shift, 0.0, 0.5);
  check_in_range(o, "around_preferred_shift [m]", around_preferred_shift, 0.0, max_around_shift);
  check_in_range(o, "max_beside_shift [m]", max_beside_shift, 0.0, 0.5);
  check_in_range(o, "max_overcome_step [m]", max_overcome_step, 0.05, 2.0);
  check_in_range(o, "max_straddle_height [m]", max_straddle_height, 0.0, 2.0);
  check_in_range(o, "stop_margin [m]", stop_margin, 0.0, 0.5);
  check_in_range(o, "stop_margin_height [m]", stop_margin_height, 0.0, 2.0);
  check_in_range(o, "overcome_step_time [s]", overcome_step_time, 0.3, 10.0);
  check_in_range(o, "over_pitch [rad]", over_pitch, 0.0, 0.6);
  check_in_range(o, "shank_lean", shank_lean, 0.0, 2.0);
  check_in_range(o, "lean_height [m]", lean_height, 0.0, 2.0);
  check_in_range(o, "lane_lean_height [m]", lane_lean_height, 0.0, lean_height);
  check_in_range(o, "max_straddle_step [m]", max_straddle_step, 0.05, max_overcome_step);
  check_in_range(o, "straddle_widening [m]", straddle_widening, 0.0, 0.2);
  check_in_range(o, "over_landing_margin [m]", over_landing_margin, 0.0, 0.3);
  check_in_range(o, "long_over_step [m]", long_over_step, 0.0, max_overcome_step);
  check_in_range(o, "max_over_height_longest [m]", max_over_height_longest, 0.0,
                 max_over_height);
}

double SstaOptions::over_height_limit(double step) const {
  if (step <= long_over_step) return max_over_height;
  const double span = max_overcome_step - long_over_step;
  const double f = span > 0.0 ? std::min(1.0, (step - long_over_step) / span) : 1.0;
  return max_over_height + f * (max_over_height_longest - max_over_height);
}

SstaPlan plan_ssta(double start_x, double distance, double step_length,
                   std::span<const Obstacle> obstacles, const StepLimits& limits,
                   const SstaOptions& options) {
  geometry::check_in_range("plan_ssta", "start_x [m]", start_x, -1e4, 1e4);
  geometry::check_in_range("plan_ssta", "distance [m]", distance, 0.0, 1e4);
  limits.validate();
  const double half_w = 0.5 * limits.nominal_step_width;
  SstaStart start;
  start.feet = {FootPose{start_x, half_w, 0.0}, FootPose{start_x, -half_w, 0.0}};
  start.next = Side::kRight;
  return plan_ssta(start, start_x + distance, step_length, obstacles, limits, options);
}

SstaPlan plan_ssta(const SstaStart& start, double goal, double step_length,
                   std::span<const Obstacle> obstacles, const StepLimits& limits,
                   const SstaOptions& options) {
  const auto clock_start = std::chrono::steady_clock::now();
  limits.validate();
  options.validate();
  geometry::check_in_range("plan_ssta", "start margin_slack [m]", start.margin_slack, 0.0,
                           options.safety_margin);
  for (const FootPose& f : start.feet) {
    geometry::check_in_range("plan_ssta", "start foot x [m]", f.x, -1e4, 1e4);
    geometry::check_in_range("plan_ssta", "start foot y [m]", f.y, -1e4, 1e4);
  }
  // The lead foot sets where the walk continues (the trailing foot steps past it); the trailing
  // foot, which obstacles behind the robot are.
  const double start_x = std::max(start.feet[0].x, start.feet[1].x);
  const double trail_x = std::min(start.feet[0].x, start.feet[1].x);
  geometry::check_in_range("plan_ssta", "goal x [m]", goal, start_x, 1e4);
  geometry::check_in_range("plan_ssta", "step_length [m]", step_length, 0.01,
                           limits.max_step_length);
  const double fl = limits.foot_length, fw = limits.foot_width;
  const double m = options.safety_margin, lm = options.lateral_margin;
  const double half_w = 0.5 * limits.nominal_step_width;
  const std::array<double, 2> foot_y{half_w, -half_w};  // Side order

  const auto lean_margin = [&](double top, bool in_lane = false) {
    const double from = in_lane ? options.lane_lean_height : options.lean_height;
    return options.shank_lean * std::max(0.0, top - from);
  };
  // A foot going over needs room to come down behind the box: it lands this much farther than
  // a step of `step` would, as far as the longest step allows.
  const auto over_landing = [&](double step) {
    return std::clamp(options.max_overcome_step - step, 0.0, options.over_landing_margin);
  };
  // Both feet around a box between them, each shifted outward: the legs straddle it.
  const auto straddles = [](const ObstaclePlan& op) {
    return op.decision == ObstacleDecision::kOvercome && op.swing[0] == SwingMode::kAround &&
           op.swing[1] == SwingMode::kAround && op.shift[0] > 0.0 && op.shift[1] < 0.0;
  };
  // How far the footholds in front of, beside and behind a straddled box stand outward: the
  // whole shift when it is passed in several steps, else at most straddle_widening.
  const auto widening = [&](const ObstaclePlan& op) -> std::array<double, 2> {
    if (!straddles(op)) return {0.0, 0.0};
    if (op.passage_steps > 1) return op.shift;
    return {std::min(op.shift[0], options.straddle_widening),
            std::max(op.shift[1], -options.straddle_widening)};
  };
  SstaPlan plan;
  // In-path obstacles, sorted along the walk, grouped where no foot fits between them.
  std::vector<Footprint> items;
  for (const Obstacle& o : obstacles) {
    if (o.ssvs_W.empty()) {
      throw std::invalid_argument("plan_ssta: obstacle " + std::to_string(o.id) +
                                  " has no SSVs");
    }
    Footprint f = footprint(o.ssvs_W);
    const double corridor = half_w + 0.5 * fw + lm;
    // Passed: behind the trailing foot's centre and ending before its toe. Feet that stepped
    // over an obstacle whose model then grew towards them (a perceived model reaching under
    // their heels) walk on; the first swing lifts away from it, RCA watching.
    const bool passed = 0.5 * (f.x0 + f.x1) < trail_x && f.x1 < trail_x + 0.5 * fl;
    const bool in_path = f.y1 > -corridor && f.y0 < corridor && f.x1 > trail_x - 0.5 * fl &&
                         !passed && f.x0 < goal + 0.5 * fl + m && f.top > 0.0;
    if (!in_path) continue;
    f.ids = {o.id};
    f.ssvs = o.ssvs_W;
    items.push_back(std::move(f));
  }
  std::sort(items.begin(), items.end(),
            [](const Footprint& a, const Footprint& b) { return a.x0 < b.x0; });
  std::vector<Footprint> groups;
  for (Footprint& f : items) {
    if (!groups.empty() && f.x0 < groups.back().x1 + fl + 2.0 * m) {
      Footprint& g = groups.back();
      g.x1 = std::max(g.x1, f.x1);
      g.y0 = std::min(g.y0, f.y0);
      g.y1 = std::max(g.y1, f.y1);
      g.top = std::max(g.top, f.top);
      g.ids.insert(g.ids.end(), f.ids.begin(), f.ids.end());
      g.ssvs.insert(g.ssvs.end(), f.ssvs.begin(), f.ssvs.end());
    } else {
      groups.push_back(std::move(f));
    }
  }

  // Decisions. leans: the stance feet's margins for their legs' lean in front of and behind
  // each obstacle overcome [m].
  std::vector<std::array<double, 2>> leans;
  for (const Footprint& g : groups) {
    ObstaclePlan op;
    op.ids = g.ids;
    op.box = geometry::gravity_aligned_box(g.ssvs);
    int overlapping = 0;
    std::array<bool, 2> overlaps{false, false};
    for (int f = 0; f < 2; ++f) {
      const double lo = foot_y[f] - 0.5 * fw, hi = foot_y[f] + 0.5 * fw;
      overlaps[f] = g.y0 < hi + lm && g.y1 > lo - lm;
      if (!overlaps[f]) continue;
      ++overlapping;
      // The smaller of the two sideways shifts that clear the box, unless it runs into the
      // other foot's path.
      const double to_left = g.y1 + lm - lo, to_right = hi - (g.y0 - lm);
      // Inward, the feet must keep their clearance and the step width its minimum.
      const double inward_room = std::min(2.0 * half_w - fw - limits.min_foot_clearance,
                                          2.0 * half_w - limits.min_step_width);
      const bool left_is_outward = f == index(Side::kLeft);
      const double outward = left_is_outward ? to_left : -to_right;
      const double inward = left_is_outward ? -to_right : to_left;
      op.shift[f] = (std::abs(inward) < std::abs(outward) && std::abs(inward) <= inward_room)
                        ? inward
                        : outward;
    }
    const std::array<double, 2> clearing_shift = op.shift;
    leans.push_back({lean_margin(g.top), lean_margin(g.top)});
    bool in_steps = false;  // may be passed in several steps, the legs straddling it
    const double height = g.top, width = g.y1 - g.y0, depth = g.x1 - g.x0;
    op.over_height = height + options.over_clearance;
    if (g.x0 < start_x + 0.5 * fl + m - start.margin_slack) {
      op.decision = ObstacleDecision::kTooLarge;
      op.reason = "within the safety margin of the starting feet";
      op.at_start = true;
    } else if (overlapping == 1 && std::abs(op.shift[overlaps[0] ? 0 : 1]) <=
                                       options.max_beside_shift) {
      op.decision = ObstacleDecision::kStepBeside;
      const int f = overlaps[0] ? 0 : 1;
      op.swing[f] = SwingMode::kAround;
      op.shift[1 - f] = 0.0;
    } else {
      const double step = depth + fl + 2.0 * (m + lean_margin(g.top));
      op.decision = ObstacleDecision::kOvercome;
      // Too deep for one step, but between the feet paths (each overlapped from the inside and
      // cleared by an outward shift) and low enough for the legs to straddle: the feet walk past
      // it in several steps, their footholds beside it shifted outward.
      const double straddle_width = 2.0 * half_w + op.shift[0] - op.shift[1];
      in_steps = overlapping == 2 && op.shift[0] > 0.0 && op.shift[1] < 0.0 &&
                 op.shift[0] <= options.max_beside_shift &&
                 -op.shift[1] <= options.max_beside_shift &&
                 straddle_width <= limits.max_step_width && height <= options.max_straddle_height;
      if (step > options.max_overcome_step && in_steps) {
        op.passage_steps = static_cast<int>(std::ceil(step / options.max_overcome_step));
        op.swing = {SwingMode::kAround, SwingMode::kAround};
      } else if (step > options.max_overcome_step) {
        op.decision = ObstacleDecision::kTooLarge;
        op.reason = "too deep: the step from in front of it to behind it would be " +
                    metres(step) + ", the longest is " + metres(options.max_overcome_step);
      }
      const bool tall = height > width;
      const double over_step = step + over_landing(step);
      const double over_limit = options.over_height_limit(over_step);
      for (int f = 0; f < 2 && op.decision == ObstacleDecision::kOvercome && op.passage_steps == 1;
           ++f) {
        if (!overlaps[f]) {
          op.shift[f] = 0.0;
          continue;
        }
        const double shift = std::abs(op.shift[f]);
        const bool around_ok = shift <= options.max_around_shift;
        const bool over_ok = height <= over_limit;
        // The preference compares the overlap itself (the paper's dy), without the margin.
        const bool small = shift - lm <= options.around_preferred_shift;
        if (around_ok && (small || tall || !over_ok)) {
          op.swing[f] = SwingMode::kAround;
        } else if (over_ok) {
          op.swing[f] = SwingMode::kOver;
          op.shift[f] = 0.0;
        } else {
          op.decision = ObstacleDecision::kTooLarge;
          op.reason = "too high (" + metres(height) + ", the highest to step over on a " +
                      metres(over_step) + " step is " + metres(over_limit) +
                      ") and too wide for the " +
                      name(static_cast<Side>(f)) + " foot to swing around (shift " +
                      metres(shift) + ", at most " + metres(options.max_around_shift) + ")";
        }
      }
    }
    if (op.decision == ObstacleDecision::kOvercome && op.swing[0] == SwingMode::kOver &&
        op.swing[1] == SwingMode::kOver) {
      // Measured with `hurdle walk` on planks across the path (4 cm deep, 2-8 cm high): the
      // second foot over rises from 0.35 m behind its stance foot and its ankle's flexion
      // reaches the hardware limit, whatever the toe pitch. One foot over per obstacle: the
      // foot with the smaller shift that clears the box goes around it if it can.
      const int f = std::abs(clearing_shift[0]) <= std::abs(clearing_shift[1]) ? 0 : 1;
      if (std::abs(clearing_shift[f]) <= options.max_around_shift) {
        op.swing[f] = SwingMode::kAround;
        op.shift[f] = clearing_shift[f];
      }
    }
    if (op.decision == ObstacleDecision::kOvercome) {
      // A stance foot in front of the obstacle while the other foot passes it (every foot but
      // one going over, which leads) has its shank lean over the obstacle as the body moves
      // onto the other foot: it stands back by the lean at the obstacle's height within its
      // sole's lane (SstaOptions::lane_lean_height), where that exceeds the lean over the
      // obstacle's top (SstaOptions::lean_height).
      const bool straddled = straddles(op);
      const std::array<double, 2> wider = widening(op);
      for (int f = 0; f < 2; ++f) {
        if (op.swing[f] == SwingMode::kOver) continue;
        const double y = foot_y[f] + wider[f];
        const double lane_top = highest_over_lane(g.ssvs, y - 0.5 * fw, y + 0.5 * fw);
        leans.back()[0] = std::max(leans.back()[0], lean_margin(lane_top, true));
      }
      const double limit = straddled ? options.max_straddle_step : options.max_overcome_step;
      const double lean_step = depth + fl + 2.0 * m + leans.back()[0] + leans.back()[1];
      const bool over = op.swing[0] == SwingMode::kOver || op.swing[1] == SwingMode::kOver;
      const double over_step = lean_step + over_landing(lean_step);
      const double over_limit = options.over_height_limit(over_step);
      if (op.passage_steps > 1 || (straddled && in_steps && lean_step > limit)) {
        // Several steps past it (as for one too deep for the longest step): each foothold
        // beside it takes the whole shift.
        op.passage_steps =
            std::max(op.passage_steps, static_cast<int>(std::ceil(lean_step / limit)));
      } else if (lean_step > limit) {
        op.decision = ObstacleDecision::kTooLarge;
        op.reason = "too deep: the step from in front of it to behind it would be " +
                    metres(lean_step) + " (a stance leg leaning over it), the longest " +
                    (straddled ? std::string("past a straddled obstacle ") : std::string()) +
                    "is " + metres(limit);
      } else if (over && height > over_limit) {
        op.decision = ObstacleDecision::kTooLarge;
        op.reason = "too high (" + metres(height) + ", the highest to step over on a " +
                    metres(over_step) + " step is " + metres(over_limit) +
                    ") with a stance leg leaning over it";
      }
    }
    if (op.decision == ObstacleDecision::kOvercome && op.swing[0] == SwingMode::kOver &&
        op.swing[1] == SwingMode::kOver) {
      op.decision = ObstacleDecision::kTooLarge;
      op.reason = "too wide for either foot to swing around it, and only one foot steps over an "
                  "obstacle (the trailing foot would rise from behind its stance foot beyond the "
                  "ankle's flexion range)";
    }
    if (op.decision == ObstacleDecision::kTooLarge) {
      op.swing = {SwingMode::kNone, SwingMode::kNone};
      op.shift = {0.0, 0.0};
    }
    plan.obstacles.push_back(op);
  }

  // Straddled boxes (both feet around, on either side): the stance feet stand wider.
  std::vector<std::array<double, 2>> straddle(groups.size(), {0.0, 0.0});
  for (std::size_t i = 0; i < groups.size(); ++i) {
    straddle[i] = widening(plan.obstacles[i]);
  }
  // Footsteps. Feet side by side at x_path; the next swing foot alternates, right first.
  double x_path = start_x;
  std::array<FootPose, 2> feet = start.feet;
  Side next = start.next;
  const auto staggered = [&] { return std::abs(feet[0].x - feet[1].x) > 1e-9; };
  // The foothold of foot f at x: shifted beside a step-beside obstacle it would stand on, or
  // whose top its leg, leaning over the sole while it stands, would reach (the lean over an
  // obstacle's top, SstaOptions::lean_height, as in front of a box that is overcome). Measured
  // on seed 664 of the 1000-scene suite: a stance sole 7 cm short of a 0.39 m high cylinder's
  // model (top 0.43 m), not shifted, had its shank touch the cylinder 20 cm ahead of the sole's
  // centre, 0.39 m up, as the body passed over it.
  auto foothold = [&](int f, double x) {
    FootPose p{x, foot_y[f], 0.0};
    for (std::size_t i = 0; i < groups.size(); ++i) {
      const ObstaclePlan& op = plan.obstacles[i];
      if (op.decision != ObstacleDecision::kStepBeside || op.swing[f] != SwingMode::kAround)
        continue;
      const double reach = 0.5 * fl + m + lean_margin(groups[i].top);
      if (x + reach > groups[i].x0 && x - reach < groups[i].x1) p.y += op.shift[f];
    }
    for (std::size_t i = 0; i < groups.size(); ++i) {
      const double w = straddle[i][f];
      const double reach = 0.5 * fl + m + lean_margin(groups[i].top, true) + 0.01;
      if (w != 0.0 && x + reach > groups[i].x0 && x - reach < groups[i].x1) p.y += w;
    }
    return p;
  };
  auto push = [&](Side swing, const FootPose& target, double height, double time,
                  SwingEdit edit) {
    Footstep s;
    s.swing = swing;
    s.target = target;
    s.step_height = height;
    s.step_time = time;
    const FootPose& from = feet[index(swing)];
    // Step beside: a swing passing a step-beside obstacle's x range goes around it.
    for (std::size_t i = 0; i < groups.size() && edit.mode == SwingMode::kNone; ++i) {
      const ObstaclePlan& op = plan.obstacles[i];
      if (op.decision != ObstacleDecision::kStepBeside ||
          op.swing[index(swing)] != SwingMode::kAround)
        continue;
      const double lo = std::min(from.x, target.x) - 0.5 * fl - m;
      const double hi = std::max(from.x, target.x) + 0.5 * fl + m;
      if (hi > groups[i].x0 && lo < groups[i].x1) {
        edit.mode = SwingMode::kAround;
        edit.shift = foot_y[index(swing)] + op.shift[index(swing)] - 0.5 * (from.y + target.y);
        edit.x_begin = groups[i].x0;
        edit.x_end = groups[i].x1;
        edit.obstacle = static_cast<int>(i);
      }
    }
    plan.footsteps.push_back(s);
    plan.edits.push_back(edit);
    feet[index(swing)] = target;
    next = other(swing);
  };
  // Walks from feet side by side at x_path to feet side by side at x_to.
  auto approach = [&](double x_to) {
    const double span = x_to - x_path;
    if (span < 1e-3) {
      // Staggered (as committed footsteps left them): the trailing foot closes.
      if (staggered()) {
        push(next, foothold(index(next), x_path), limits.step_height, limits.step_time, {});
      }
      return;
    }
    const int n = static_cast<int>(std::ceil(span / step_length - 1e-9));
    const double l = span / n;
    for (int k = 1; k <= n; ++k) {
      push(next, foothold(index(next), x_path + k * l), limits.step_height, limits.step_time, {});
    }
    push(next, foothold(index(next), x_to), limits.step_height, limits.step_time, {});  // close
    x_path = x_to;
  };

  for (std::size_t i = 0; i < groups.size(); ++i) {
    ObstaclePlan& op = plan.obstacles[i];
    const Footprint& g = groups[i];
    if (op.decision == ObstacleDecision::kStepBeside) continue;
    double x_before = g.x0 - m - leans[i][0] - 0.5 * fl;
    double x_after = g.x1 + m + leans[i][1] + 0.5 * fl;
    if (op.swing[0] == SwingMode::kOver || op.swing[1] == SwingMode::kOver) {
      x_after += over_landing(x_after - x_before);
    }
    if (op.decision == ObstacleDecision::kTooLarge) {
      const double back = g.top >= options.stop_margin_height ? options.stop_margin : 0.0;
      x_before -= back;
      plan.stop_overrun = std::max(0.0, x_path - x_before);
      approach(std::min(x_before, goal));
      plan.stops_early = true;
      plan.stop_reason = "obstacle " + std::to_string(g.ids.front()) +
                         " is too large: " + op.reason + "; the robot stops " +
                         metres(m + leans[i][0] + back) + " in front of it";
      break;
    }
    if (x_before > goal) break;  // the walk ends before it
    approach(x_before);
    if (x_path < x_before) {
      // The feet stood less than a millimetre behind x_before (approach() closes them where
      // they are): the steps over start there and land as much earlier (up to 1 mm inside the
      // safety margin behind the obstacle), so that no step is longer than the one decided
      // (seed 97 of the perception suite: 0.520459 m > 0.52 m).
      x_after -= x_before - x_path;
      x_before = x_path;
    }
    // A foot going over leads: lifting high from behind the stance foot is where the ankle's
    // flexion limit binds first.
    if (op.swing[index(other(next))] == SwingMode::kOver && op.swing[index(next)] != SwingMode::kOver) {
      next = other(next);
    }
    // A foot going around an obstacle that the other foot walks past leads too: trailing the
    // other foot's step past it, it would lift off about a step behind its stance foot, the
    // shank leaning forward over the obstacle in its lane (1000-scene suite, seed 824: RCA held
    // the shank off a 0.36 m rock and the ankle's flexion reached its hardware limit).
    if (op.swing[index(other(next))] == SwingMode::kAround &&
        op.swing[index(next)] == SwingMode::kNone) {
      next = other(next);
    }
    // Feet straddling it: the one whose swing leaves its (widened) foothold's line the farther
    // goes second, so that it passes the obstacle beside and behind its stance foot. Leading,
    // it passed 0.24 m ahead of the stance foot and 0.37 m beside it, and the swing hip's
    // adduction reached its hardware limit (seed 4001's suite: 4770, 4903); the paper's
    // Experiment 2 straddles as wide, its wider swing second.
    if (op.passage_steps == 1 && straddles(op)) {
      const auto excursion = [&](Side s) {
        return std::abs(op.shift[index(s)] - straddle[i][index(s)]);
      };
      if (excursion(next) > excursion(other(next))) next = other(next);
    }
    // Both feet to x_after; an obstacle passed in several steps: side by side at each of
    // passage_steps stops on the way, the swings beside it on the widened footholds' line.
    for (int k = 1; k <= op.passage_steps; ++k) {
      const double xk = x_before + (x_after - x_before) * k / op.passage_steps;
      for (int j = 0; j < 2; ++j) {
        const Side s = next;
        const int f = index(s);
        SwingEdit e;
        e.mode = op.swing[f];
        e.height = op.over_height;
        e.shift = op.shift[f] - straddle[i][f];  // beyond the (widened) footholds
        e.x_begin = g.x0;
        e.x_end = g.x1;
        e.pitch = options.over_pitch;
        e.obstacle = static_cast<int>(i);
        const double h = e.mode == SwingMode::kOver ? op.over_height : limits.step_height;
        push(s, foothold(f, xk), h, options.overcome_step_time, e);
      }
    }
    x_path = x_after;
  }
  if (!plan.stops_early) approach(std::max(goal, x_path));
  if (plan.footsteps.empty()) {
    // Nothing to walk: a closing step in place keeps the walk well formed.
    push(next, feet[index(next)], limits.step_height, limits.step_time, {});
  }
  (void)staggered;

  // Every footstep within the limits (a step over an obstacle may be longer and higher).
  StepLimits over = limits;
  over.max_step_length = std::max(limits.max_step_length, options.max_overcome_step);
  over.max_step_height = std::max(limits.max_step_height,
                                  options.max_over_height + options.over_clearance);
  over.max_step_time = std::max(limits.max_step_time, options.overcome_step_time);
  over.max_step_width = std::max(limits.max_step_width,
                                 limits.nominal_step_width + options.max_beside_shift);
  std::array<FootPose, 2> at = start.feet;
  for (std::size_t k = 0; k < plan.footsteps.size(); ++k) {
    const Footstep& s = plan.footsteps[k];
    StepPlanner::check(plan.edits[k].obstacle >= 0 ? over : limits, s, at[index(other(s.swing))],
                       "plan_ssta: footstep " + std::to_string(k));
    at[index(s.swing)] = s.target;
  }
  plan.planning_time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - clock_start)
          .count();
  return plan;
}

SwingSupportPoints adapt_swing(const SwingSupportPoints& points, const SwingEdit& edit,
                               double foot_length) {
  if (edit.mode == SwingMode::kNone) return points;
  SwingSupportPoints p = points;
  const Vector6d from = points.w.front(), to = points.w.back();
  if (edit.mode == SwingMode::kAround) {
    // The whole shift where the sole is beside the box or its heel within kBehindMargin past
    // the box's back, half of it before and after (a foot far behind its stance foot reaches
    // sideways badly). The margin behind: the sole comes back inward between support points,
    // and a heel that has only just passed the box's back swings inward over its edge (random
    // suite seed 4025: a right heel 0.2 mm from a box's back edge, in contact once SSTA read
    // the box's footprint as its SSVs' own extent).
    constexpr double kBehindMargin = 0.03;  // [m]
    const double half = 0.5 * foot_length;
    for (std::size_t i = 1; i + 1 < p.w.size(); ++i) {
      const double x = p.w[i](0);
      const bool beside = x + half > edit.x_begin && x - half < edit.x_end + kBehindMargin;
      p.w[i](1) += (beside ? 1.0 : 0.5) * edit.shift;
    }
    p.validate(std::min(from(2), to(2)));
    return p;
  }
  // Over: rise nearly straight up to the height before the toe reaches the box, cross it level,
  // come down after the heel has left it. Toes down while rising (the ankle's flexion limit binds
  // first on the rear foot), level across and while coming down (a raised toe lowers the heel
  // onto the box's back edge).
  const double half = 0.5 * foot_length;
  const double dx = to(0) - from(0);
  const double x_rise = std::clamp(edit.x_begin - half, from(0) + 0.1 * dx, from(0) + 0.4 * dx);
  const double x_fall = std::clamp(edit.x_end + half, from(0) + 0.6 * dx, from(0) + 0.9 * dx);
  auto at = [&](double x, double z, double pitch) {
    const double u = dx != 0.0 ? (x - from(0)) / dx : 0.5;
    Vector6d w = from + u * (to - from);
    w(0) = x;
    w(2) = z;
    w(4) = pitch;
    return w;
  };
  p.s = {0.0, 0.25, 0.5, 0.75, 1.0};
  p.w = {from, at(x_rise, edit.height, edit.pitch),
         at(0.5 * (from(0) + to(0)), edit.height + 0.01, 0.0), at(x_fall, edit.height, 0.0), to};
  p.validate(std::min(from(2), to(2)));
  return p;
}

}  // namespace hurdle::walking
