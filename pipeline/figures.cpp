#include "pipeline/figures.hpp"

#include <plstream.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "geometry/bounding_box.hpp"
#include "pipeline/ground_truth.hpp"

namespace hurdle::pipeline {

namespace {

using walking::Side;
using walking::WalkLog;
using walking::WalkSample;

// Colour map 0 entries, set in open().
enum Colour {
  kBackground = 0,
  kBlack = 1,
  kGreen = 2,
  kRed = 3,
  kGrey = 4,
  kLightRed = 5,
  kBlue = 6,
  kOrange = 7
};

struct Plot {
  plstream pls;
  Plot(const std::string& path, int width, int height) {
    pls.sdev("pngcairo");
    pls.sfnam(path.c_str());
    pls.spage(0.0, 0.0, width, height, 0, 0);
    pls.scol0(kBackground, 255, 255, 255);
    pls.scol0(kBlack, 0, 0, 0);
    pls.scol0(kGreen, 0, 150, 0);
    pls.scol0(kRed, 210, 0, 0);
    pls.scol0(kGrey, 110, 110, 110);
    pls.scol0(kLightRed, 255, 200, 200);
    pls.scol0(kBlue, 30, 90, 220);
    pls.scol0(kOrange, 240, 140, 0);
    pls.init();
  }
  void line(const std::vector<PLFLT>& x, const std::vector<PLFLT>& y, Colour c, int style) {
    if (x.size() < 2) return;
    pls.col0(c);
    pls.lsty(style);
    pls.width(style == 1 ? 2.0 : 1.5);
    pls.line(static_cast<PLINT>(x.size()), x.data(), y.data());
    pls.lsty(1);
    pls.width(1.0);
  }
  void polygon(std::vector<PLFLT> x, std::vector<PLFLT> y, Colour edge, Colour fill) {
    if (fill != kBackground) {
      pls.col0(fill);
      pls.fill(static_cast<PLINT>(x.size()), x.data(), y.data());
    }
    x.push_back(x.front());
    y.push_back(y.front());
    line(x, y, edge, 1);
  }
  // A legend entry drawn in the viewport's own coordinates (fractions of its box).
  void key(double fx, double fy, const char* text, Colour c, int style) {
    PLFLT xmin, xmax, ymin, ymax;
    pls.gvpw(xmin, xmax, ymin, ymax);
    const double x0 = xmin + fx * (xmax - xmin), y0 = ymin + fy * (ymax - ymin);
    const double dx = 0.05 * (xmax - xmin);
    line({x0, x0 + dx}, {y0, y0}, c, style);
    pls.col0(kBlack);
    pls.ptex(x0 + 1.2 * dx, y0, 1.0, 0.0, 0.0, text);
  }
};

void check_written(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec) || std::filesystem::file_size(path, ec) == 0) {
    throw std::runtime_error("cannot write " + path);
  }
}

}  // namespace

void write_walk_figures(const WalkLog& log, const std::string& dir) {
  if (log.samples.empty()) throw std::invalid_argument("write_walk_figures: the walk is empty");
  const double foot_l = 0.22, foot_w = 0.14;

  // Fig. 3: top view.
  {
    const std::string path = (std::filesystem::path(dir) / "fig3.png").string();
    double xmin = 1e9, xmax = -1e9, ymin = -0.35, ymax = 0.35;
    for (const WalkSample& w : log.samples) {
      for (int f = 0; f < 2; ++f) {
        xmin = std::min(xmin, w.achieved.X_WF[f].translation().x());
        xmax = std::max(xmax, w.achieved.X_WF[f].translation().x());
        ymin = std::min(ymin, w.achieved.X_WF[f].translation().y() - 0.1);
        ymax = std::max(ymax, w.achieved.X_WF[f].translation().y() + 0.1);
      }
    }
    for (const walking::Obstacle& o : log.obstacle_models) {
      const geometry::AxisAlignedBox b = geometry::axis_aligned_box(o.ssvs_W);
      xmin = std::min(xmin, b.min.x());
      xmax = std::max(xmax, b.max.x());
      ymin = std::min(ymin, b.min.y() - 0.05);
      ymax = std::max(ymax, b.max.y() + 0.05);
    }
    xmin -= 0.2;
    xmax += 0.2;
    Plot p(path, 1200, 520);
    p.pls.col0(kBlack);
    p.pls.env(xmin, xmax, ymin, ymax, 1, 0);
    p.pls.lab("x [m] (walking direction)", "y [m]",
              "Fig. 3: feet (left green, right black), obstacle boxes (red), TCP paths: ideal "
              "dashed, walked solid");
    // The obstacles' bounding boxes as SSTA reads them: their SSVs' extent along and across
    // the walk.
    for (const walking::Obstacle& o : log.obstacle_models) {
      const geometry::AxisAlignedBox b = geometry::axis_aligned_box(o.ssvs_W);
      const std::vector<PLFLT> x{b.min.x(), b.max.x(), b.max.x(), b.min.x()};
      const std::vector<PLFLT> y{b.min.y(), b.min.y(), b.max.y(), b.max.y()};
      p.polygon(x, y, kRed, kLightRed);
    }
    // Stance feet: every foothold (the start and each footstep's target).
    auto sole = [&](double cx, double cy, double yaw, Colour colour) {
      const double c = std::cos(yaw), s = std::sin(yaw);
      std::vector<PLFLT> x, y;
      for (const auto& [u, v] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
        const double dx = 0.5 * u * foot_l, dy = 0.5 * v * foot_w;
        x.push_back(cx + c * dx - s * dy);
        y.push_back(cy + s * dx + c * dy);
      }
      p.polygon(x, y, colour, kBackground);
    };
    const walking::TaskReference& first = log.samples.front().ideal;
    for (int f = 0; f < 2; ++f) {
      sole(first.X_WF[f].translation().x(), first.X_WF[f].translation().y(), 0.0,
           f == 0 ? kGreen : kBlack);
    }
    for (const walking::Footstep& s : log.footsteps) {
      sole(s.target.x, s.target.y, s.target.yaw, s.swing == Side::kLeft ? kGreen : kBlack);
    }
    for (int f = 0; f < 2; ++f) {
      std::vector<PLFLT> xi, yi, xa, ya;
      for (const WalkSample& w : log.samples) {
        xi.push_back(w.ideal.X_WF[f].translation().x());
        yi.push_back(w.ideal.X_WF[f].translation().y());
        xa.push_back(w.achieved.X_WF[f].translation().x());
        ya.push_back(w.achieved.X_WF[f].translation().y());
      }
      const Colour c = f == 0 ? kGreen : kBlack;
      p.line(xi, yi, c, 2);
      p.line(xa, ya, c, 1);
    }
  }
  check_written((std::filesystem::path(dir) / "fig3.png").string());

  // Fig. 4: z_F and y_F over time.
  {
    const std::string path = (std::filesystem::path(dir) / "fig4.png").string();
    Plot p(path, 1200, 800);
    p.pls.ssub(1, 2);
    const double t0 = log.samples.front().t, t1 = log.samples.back().t;
    for (int panel = 0; panel < 2; ++panel) {
      const int c = panel == 0 ? 2 : 1;  // z, then y
      double lo = 1e9, hi = -1e9;
      std::vector<PLFLT> t;
      std::array<std::vector<PLFLT>, 2> ideal, tracked;
      for (const WalkSample& w : log.samples) {
        t.push_back(w.t);
        for (int f = 0; f < 2; ++f) {
          ideal[f].push_back(w.ideal.X_WF[f].translation()[c]);
          tracked[f].push_back(w.achieved.X_WF[f].translation()[c]);
          lo = std::min({lo, ideal[f].back(), tracked[f].back()});
          hi = std::max({hi, ideal[f].back(), tracked[f].back()});
        }
      }
      const double pad = 0.08 * std::max(hi - lo, 0.05);
      p.pls.adv(0);
      p.pls.col0(kBlack);
      p.pls.vsta();
      // Headroom above the curves for the key.
      p.pls.wind(t0, t1, lo - pad, hi + pad + 0.35 * (hi - lo + 2.0 * pad));
      p.pls.box("bcnst", 0.0, 0, "bcnstv", 0.0, 0);
      p.pls.lab("t [s]", panel == 0 ? "z_F [m]" : "y_F [m]",
                panel == 0 ? "Fig. 4: vertical motion of the feet's TCP (ideal dashed, with RCA "
                             "solid; right black, left green)"
                           : "lateral motion of the feet's TCP");
      for (int f = 0; f < 2; ++f) {
        const Colour col = f == 0 ? kGreen : kBlack;
        p.line(t, ideal[f], col, 2);
        p.line(t, tracked[f], col, 1);
      }
      p.key(0.50, 0.93, "right, with RCA", kBlack, 1);
      p.key(0.50, 0.85, "right, ideal", kBlack, 2);
      p.key(0.76, 0.93, "left, with RCA", kGreen, 1);
      p.key(0.76, 0.85, "left, ideal", kGreen, 2);
    }
  }
  check_written((std::filesystem::path(dir) / "fig4.png").string());
}

void write_clearance_figure(const WalkLog& log, const GroundTruthReport& truth,
                            const std::string& dir) {
  if (log.samples.empty()) throw std::invalid_argument("write_clearance_figure: the walk is empty");
  if (truth.clearance_m.size() != log.samples.size() ||
      truth.floor_clearance_m.size() != log.samples.size()) {
    throw std::invalid_argument("write_clearance_figure: expected the ground truth of this walk (" +
                                std::to_string(log.samples.size()) + " cycles), got " +
                                std::to_string(truth.clearance_m.size()) + " cycles");
  }
  const std::string path = (std::filesystem::path(dir) / "clearance.png").string();
  const std::size_t n = log.samples.size();
  // In cm; the sentinels (nothing within the ground truth's reach, no obstacle SSVs) are gaps.
  std::vector<PLFLT> t(n), gt(n), ssv(n), floor(n);
  double lo = 0.0, hi = 5.0;
  auto cm = [](double v) { return std::isfinite(v) && std::abs(v) < 1e8 ? 100.0 * v : NAN; };
  for (std::size_t k = 0; k < n; ++k) {
    t[k] = log.samples[k].t;
    gt[k] = cm(truth.clearance_m[k]);
    ssv[k] = log.obstacle_models.empty() ? NAN : cm(log.samples[k].min_obstacle_distance);
    floor[k] = cm(truth.floor_clearance_m[k]);
    for (const double v : {gt[k], ssv[k], floor[k]}) {
      if (!std::isnan(v)) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
  }
  hi = std::min(hi, 40.0);  // far away the curves leave the picture: the interest is near 0
  const double pad = 0.05 * (hi - lo);
  {
    Plot p(path, 1200, 560);
    p.pls.schr(0.0, 0.8);
    p.pls.col0(kBlack);
    // The top quarter is kept free for the legend.
    p.pls.env(t.front(), t.back(), lo - pad, hi + pad + 0.36 * (hi - lo), 0, 0);
    p.pls.lab("t [s]", "clearance [cm] (cut at 40 cm)",
              "Clearance between the robot and the obstacles over the walk");
    p.line({t.front(), t.back()}, {0.0, 0.0}, kRed, 2);
    // One polyline per run of finite values.
    auto curve = [&](const std::vector<PLFLT>& v, Colour c, int style) {
      std::vector<PLFLT> x, y;
      for (std::size_t k = 0; k <= n; ++k) {
        if (k < n && !std::isnan(v[k])) {
          x.push_back(t[k]);
          y.push_back(v[k]);
        } else {
          p.line(x, y, c, style);
          x.clear();
          y.clear();
        }
      }
    };
    curve(floor, kGrey, 2);
    curve(ssv, kOrange, 2);
    curve(gt, kBlue, 1);
    p.key(0.03, 0.94, "true: robot solids to the true meshes", kBlue, 1);
    p.key(0.03, 0.88, "SSV: collision model to the obstacle SSVs", kOrange, 2);
    p.key(0.03, 0.82, "floor: lowest swing solid", kGrey, 2);
    if (truth.min_clearance_m < 1e8 && truth.closest.t >= t.front()) {
      PLFLT x = truth.closest.t, y = 100.0 * truth.min_clearance_m;
      p.pls.col0(kRed);
      p.pls.poin(1, &x, &y, 4);
      char text[160];
      std::snprintf(text, sizeof text, "least true clearance %.1f cm at t = %.2f s (%s)", y, x,
                    truth.closest.link.c_str());
      // Named in the legend, where it overlaps no curve.
      PLFLT xmin, xmax, ymin, ymax;
      p.pls.gvpw(xmin, xmax, ymin, ymax);
      PLFLT kx = xmin + 0.055 * (xmax - xmin), ky = ymin + 0.76 * (ymax - ymin);
      p.pls.poin(1, &kx, &ky, 4);
      p.pls.col0(kBlack);
      p.pls.ptex(xmin + 0.09 * (xmax - xmin), ky, 1.0, 0.0, 0.0, text);
    }
  }
  check_written(path);
}

void write_outcome_plot(const std::vector<OutcomePoint>& points, const std::string& path,
                        const std::string& title) {
  double hmax = 0.3, wmax = 0.5;
  for (const OutcomePoint& q : points) {
    hmax = std::max(hmax, q.height_m);
    wmax = std::max(wmax, q.width_m);
  }
  {
    Plot p(path, 1000, 760);
    p.pls.col0(kBlack);
    p.pls.env(0.0, 1.05 * hmax, 0.0, 1.05 * wmax, 0, 0);
    p.pls.lab("height of the tallest obstacle [m]", "width of the widest obstacle (across the walk) [m]",
              title.c_str());
    // Outcome order: crossed, stopped safely, collided, failed.
    const std::array<Colour, 4> colour{kGreen, kBlue, kRed, kOrange};
    for (const OutcomePoint& q : points) {
      PLFLT x = q.height_m, y = q.width_m;
      p.pls.col0(colour[std::clamp(q.outcome, 0, 3)]);
      const PLINT marker[] = {4, 6, 5};  // circle: passable, square: marginal, cross: impassable
      p.pls.poin(1, &x, &y, marker[std::clamp(q.label, 0, 2)]);
    }
    // Keys in the viewport's corner.
    PLFLT xmin, xmax, ymin, ymax;
    p.pls.gvpw(xmin, xmax, ymin, ymax);
    const char* names[] = {"crossed", "stopped safely", "collided", "failed"};
    for (int i = 0; i < 7; ++i) {
      PLFLT x = xmin + 0.70 * (xmax - xmin), y = ymin + (0.95 - 0.05 * i) * (ymax - ymin);
      p.pls.col0(i < 4 ? colour[i] : kBlack);
      const char* labels[] = {"label passable", "label marginal", "label impassable"};
      const PLINT marker[] = {4, 6, 5};
      p.pls.poin(1, &x, &y, i < 4 ? 4 : marker[i - 4]);
      p.pls.col0(kBlack);
      p.pls.ptex(x + 0.03 * (xmax - xmin), y, 1.0, 0.0, 0.0, i < 4 ? names[i] : labels[i - 4]);
    }
  }
  check_written(path);
}

}  // namespace hurdle::pipeline
