#include "pipeline/report_html.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "geometry/bounding_box.hpp"
#include "pipeline/ground_truth.hpp"
#include "pipeline/report_assets.hpp"
#include "walking/kinematics.hpp"

namespace hurdle::pipeline {

namespace {

using nlohmann::json;

// Millimetres are enough for a picture and keep the page small.
double mm(double x) { return std::round(x * 1000.0) / 1000.0; }
double q4(double x) { return std::round(x * 10000.0) / 10000.0; }

// NaN and the "nothing near" sentinels become null (a gap in the plot).
json value_or_null(double v) {
  if (!std::isfinite(v) || std::abs(v) >= 1e8) return nullptr;
  return std::round(v * 10000.0) / 10000.0;  // 0.1 mm
}

void push_point(json& a, const Eigen::Vector3d& p) {
  a.push_back(mm(p.x()));
  a.push_back(mm(p.y()));
  a.push_back(mm(p.z()));
}

json mesh_json(const geometry::TriangleMesh& m) {
  json v = json::array(), f = json::array();
  for (const Eigen::Vector3d& p : m.vertices) push_point(v, p);
  for (const auto& t : m.triangles) {
    f.push_back(t[0]);
    f.push_back(t[1]);
    f.push_back(t[2]);
  }
  return {{"v", std::move(v)}, {"f", std::move(f)}};
}

// An SSV's surface within 4 mm (and a fifth of its radius): smooth enough to look at, a few
// hundred triangles each.
json ssv_json(const geometry::Ssv& s) {
  const double deviation = std::clamp(0.2 * s.radius(), 5e-4, 4e-3);
  return mesh_json(geometry::tessellate(s, deviation).mesh);
}

json obstacles_json(const std::vector<walking::Obstacle>& obstacles) {
  json a = json::array();
  for (const walking::Obstacle& o : obstacles) {
    json ssvs = json::array();
    for (const geometry::Ssv& s : o.ssvs_W) ssvs.push_back(ssv_json(s));
    a.push_back({{"id", o.id}, {"ssvs", std::move(ssvs)}});
  }
  return a;
}

void push_pose(json& a, const Eigen::Isometry3d& X) {
  push_point(a, X.translation());
  const Eigen::Quaterniond q(X.rotation());
  a.push_back(q4(q.x()));
  a.push_back(q4(q.y()));
  a.push_back(q4(q.z()));
  a.push_back(q4(q.w()));
}

json series_json(const std::vector<ReportSeries>& series) {
  json a = json::array();
  for (const ReportSeries& s : series) {
    json v = json::array();
    for (const double x : s.values) v.push_back(value_or_null(x));
    a.push_back({{"name", s.name}, {"colour", s.colour}, {"dashed", s.dashed}, {"values", v}});
  }
  return a;
}

void replace_once(std::string& text, const std::string& what, const std::string& with) {
  const std::size_t at = text.find(what);
  if (at == std::string::npos) {
    throw std::logic_error("write_report_html: the page template lacks " + what);
  }
  text.replace(at, what.size(), with);
}

std::string fixed(double v, int digits, const char* unit) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f%s%s", digits, v, *unit ? " " : "", unit);
  return buf;
}

}  // namespace

bool report_has_3d_view() { return !detail::three_js().empty(); }

void ReportOptions::validate() const {
  if (!std::isfinite(frame_rate_hz) || frame_rate_hz <= 0.0 || frame_rate_hz > 500.0) {
    throw std::invalid_argument("ReportOptions: expected frame_rate_hz in (0, 500] [Hz], got " +
                                std::to_string(frame_rate_hz));
  }
  if (!std::isfinite(plot_rate_hz) || plot_rate_hz <= 0.0 || plot_rate_hz > 500.0) {
    throw std::invalid_argument("ReportOptions: expected plot_rate_hz in (0, 500] [Hz], got " +
                                std::to_string(plot_rate_hz));
  }
  for (const Eigen::Vector3d& p : perceived_points_W) {
    if (!p.allFinite()) {
      throw std::invalid_argument(
          "ReportOptions: expected finite perceived_points_W, got NaN or inf");
    }
  }
}

ReportContent from_walk(const datasets::Scene& scene, const walking::RobotModel& robot,
                        const walking::CollisionModel& collision, const walking::WalkLog& log,
                        const ReportOptions& options) {
  options.validate();
  if (log.samples.empty()) throw std::invalid_argument("from_walk: the walk is empty");
  if (log.states.size() != log.samples.size()) {
    throw std::invalid_argument("from_walk: expected one state per sample, got " +
                                std::to_string(log.states.size()) + " states for " +
                                std::to_string(log.samples.size()) + " samples");
  }
  GroundTruthReport computed;
  const GroundTruthReport* truth = options.truth;
  if (!truth) {
    computed = check_ground_truth(scene, robot, collision, log);
    truth = &computed;
  }
  if (truth->clearance_m.size() != log.samples.size()) {
    throw std::invalid_argument("from_walk: expected the ground truth of this walk (" +
                                std::to_string(log.samples.size()) + " cycles), got " +
                                std::to_string(truth->clearance_m.size()) + " cycles");
  }

  ReportContent c;
  c.title = options.title;
  c.subtitle = options.subtitle;
  c.perceived_obstacles = options.perceived_obstacles;
  c.perceived_points_W = options.perceived_points_W;
  for (const datasets::SceneObstacle& o : scene.obstacles) {
    ReportMesh m;
    m.id = o.id;
    m.label = std::string(datasets::to_string(o.shape.kind)) + " " + std::to_string(o.id);
    m.mesh_W = o.mesh_W(0.0);
    m.v_W = o.v_W;
    m.move_from = o.move_from;
    c.obstacle_meshes.push_back(std::move(m));
  }
  c.obstacles = log.obstacle_models;
  for (const walking::CollisionSegment& s : collision.segments) {
    c.segments.push_back({s.body_name, s.ssvs_B, s.solids_B});
  }

  // Animation frames at frame_rate_hz, the last sample always among them.
  walking::KinematicsData kin(robot);
  const double frame_dt = 1.0 / options.frame_rate_hz, plot_dt = 1.0 / options.plot_rate_hz;
  double next_frame = log.samples.front().t;
  const std::size_t n = log.samples.size();
  for (std::size_t k = 0; k < n; ++k) {
    const double t = log.samples[k].t;
    if (t + 1e-9 < next_frame && k + 1 != n) continue;
    next_frame = t + frame_dt;
    walking::forward_kinematics(robot, log.states[k], kin);
    ReportFrame f;
    f.t = t;
    for (const walking::CollisionSegment& s : collision.segments) {
      f.X_WB.push_back(kin.X_WB.at(static_cast<std::size_t>(s.body)));
    }
    c.frames.push_back(std::move(f));
  }

  // Plot series: the clearances' least value over each interval (a short dip stays visible),
  // the soles' heights at its first cycle.
  ReportSeries truth_series{"true: robot solids to the true meshes", "#1f5fbf", false, {}};
  ReportSeries ssv_series{"SSV: collision model to the obstacle SSVs", "#e07b00", true, {}};
  ReportSeries floor_series{"floor: lowest swing solid", "#777777", true, {}};
  std::array<ReportSeries, 2> sole{ReportSeries{"left sole, walked", "#2ca02c", false, {}},
                                   ReportSeries{"right sole, walked", "#222222", false, {}}};
  std::array<ReportSeries, 2> ideal{ReportSeries{"left sole, ideal (w0)", "#2ca02c", true, {}},
                                    ReportSeries{"right sole, ideal (w0)", "#222222", true, {}}};
  const bool has_obstacles = !log.obstacle_models.empty() || !scene.obstacles.empty();
  for (std::size_t k = 0; k < n;) {
    const double t_begin = log.samples[k].t;
    double gt = 1e9, ssv = 1e9, fl = 1e9;
    const std::size_t first = k;
    for (; k < n && log.samples[k].t < t_begin + plot_dt - 1e-9; ++k) {
      gt = std::min(gt, truth->clearance_m[k]);
      ssv = std::min(ssv, log.samples[k].min_obstacle_distance);
      fl = std::min(fl, truth->floor_clearance_m[k]);
    }
    c.series_t.push_back(t_begin);
    truth_series.values.push_back(gt);
    ssv_series.values.push_back(ssv);
    floor_series.values.push_back(fl);
    for (int f = 0; f < 2; ++f) {
      const Eigen::Vector3d p =
          log.samples[first].achieved.X_WF[static_cast<std::size_t>(f)].translation();
      sole[static_cast<std::size_t>(f)].values.push_back(p.z());
      ideal[static_cast<std::size_t>(f)].values.push_back(
          log.samples[first].ideal.X_WF[static_cast<std::size_t>(f)].translation().z());
      c.foot_paths_W[static_cast<std::size_t>(f)].push_back(p);
    }
  }
  // The floor drawn: a metre beyond the feet's paths and the obstacles, at least 3 m either way.
  double extent = 3.0;
  for (const auto& path : c.foot_paths_W) {
    for (const Eigen::Vector3d& p : path)
      extent = std::max(extent, p.head<2>().cwiseAbs().maxCoeff() + 1.0);
  }
  for (const ReportMesh& m : c.obstacle_meshes) {
    for (const Eigen::Vector3d& p : m.mesh_W.vertices)
      extent = std::max(extent, p.head<2>().cwiseAbs().maxCoeff() + 1.0);
  }
  c.floor_half_extent = std::ceil(std::min(extent, scene.floor_half_extent));
  if (has_obstacles) {
    c.clearance_m = {truth_series, ssv_series};
  }
  c.clearance_m.push_back(floor_series);
  c.foot_height_m = {sole[0], ideal[0], sole[1], ideal[1]};

  // Numbers: the walk's report (with the ground truth's clearance when it was put in).
  walking::WalkReport r = log.report;
  use_ground_truth(*truth, r);
  auto& s = c.summary;
  s.emplace_back("walk", r.completed ? "completed" : "STOPPED: " + r.stop_reason);
  s.emplace_back("footsteps, duration",
                 std::to_string(r.steps) + ", " + fixed(r.duration_s, 2, "s"));
  if (!r.reached_goal) s.emplace_back("stopped before the goal", r.ssta_stop_reason);
  if (has_obstacles) {
    s.emplace_back("min true clearance",
                   fixed(100.0 * r.min_clearance_m, 1, "cm") +
                       (r.closest_link.empty()
                            ? ""
                            : " (" + r.closest_link + ", t = " + fixed(r.closest_t, 2, "s") + ")"));
    s.emplace_back("min SSV clearance", fixed(100.0 * r.ssv_min_clearance_m, 1, "cm"));
  }
  s.emplace_back("collisions (contact cycles)",
                 std::to_string(r.collisions) + " (" + std::to_string(r.contact_cycles) + ")");
  s.emplace_back("min floor clearance, swing solids",
                 fixed(100.0 * r.min_floor_clearance_m, 2, "cm"));
  s.emplace_back("max sole height left / right",
                 fixed(100.0 * r.max_swing_height_m[0], 1, "") + " / " +
                     fixed(100.0 * r.max_swing_height_m[1], 1, "cm"));
  s.emplace_back("max lateral shift left / right",
                 fixed(100.0 * r.max_lateral_shift_m[0], 1, "") + " / " +
                     fixed(100.0 * r.max_lateral_shift_m[1], 1, "cm"));
  s.emplace_back("max task error", fixed(1000.0 * r.max_task_error_m, 2, "mm"));
  s.emplace_back("min self distance", fixed(100.0 * r.min_self_distance_m, 1, "cm"));
  s.emplace_back("min ZMP margin planned / achieved",
                 fixed(100.0 * r.min_zmp_margin_m, 1, "") + " / " +
                     fixed(100.0 * r.min_achieved_zmp_margin_m, 1, "cm"));
  s.emplace_back("control cycle (median / max)",
                 fixed(r.cycle_time_us, 0, "") + " / " + fixed(r.cycle_time_max_us, 0, "us"));
  for (const walking::ObstaclePlan& op : log.obstacles) {
    std::string line = "obstacle";
    for (const geometry::ObstacleId id : op.ids) {
      line += ' ';
      line += std::to_string(id);
    }
    line += ": " + std::string(walking::to_string(op.decision));
    if (op.decision == walking::ObstacleDecision::kOvercome ||
        op.decision == walking::ObstacleDecision::kStepBeside) {
      for (int f = 0; f < 2; ++f) {
        const walking::SwingMode m = op.swing[static_cast<std::size_t>(f)];
        line += std::string(f == 0 ? "; left " : ", right ") + walking::to_string(m);
        if (m == walking::SwingMode::kAround) {
          line += " (shift " + fixed(100.0 * op.shift[static_cast<std::size_t>(f)], 1, "cm") + ")";
        } else if (m == walking::SwingMode::kOver) {
          line += " (sole " + fixed(100.0 * op.over_height, 1, "cm") + " high)";
        }
      }
    }
    if (!op.reason.empty()) line += ": " + op.reason;
    c.decisions.push_back(line);
  }
  return c;
}

void write_report_html(const ReportContent& c, const std::string& path) {
  const std::size_t nseg = c.segments.size();
  json d;
  d["title"] = c.title;
  d["subtitle"] = c.subtitle;
  d["version"] = HURDLE_VERSION_STRING;
  d["three"] = detail::three_js_version();
  d["floor_half_extent"] = c.floor_half_extent;

  // The scene's extent (meshes, SSVs, feet) frames the first view.
  Eigen::AlignedBox3d bounds;
  bounds.extend(Eigen::Vector3d(-0.3, -0.4, 0.0));
  bounds.extend(Eigen::Vector3d(0.3, 0.4, 1.8));
  json meshes = json::array();
  for (const ReportMesh& m : c.obstacle_meshes) {
    for (const Eigen::Vector3d& p : m.mesh_W.vertices) bounds.extend(p);
    meshes.push_back({{"id", m.id},
                      {"label", m.label},
                      {"mesh", mesh_json(m.mesh_W)},
                      {"v", {m.v_W.x(), m.v_W.y(), m.v_W.z()}},
                      {"move_from", m.move_from}});
  }
  d["meshes"] = std::move(meshes);
  d["obstacles"] = obstacles_json(c.obstacles);
  d["perceived"] = obstacles_json(c.perceived_obstacles);
  // At most 60,000 points of the cloud (every k-th).
  json cloud = json::array();
  const std::size_t stride = c.perceived_points_W.size() / 60000 + 1;
  for (std::size_t i = 0; i < c.perceived_points_W.size(); i += stride) {
    push_point(cloud, c.perceived_points_W[i]);
  }
  d["cloud"] = std::move(cloud);

  json segments = json::array();
  for (const ReportSegment& s : c.segments) {
    json ssvs = json::array(), solids = json::array();
    for (const geometry::Ssv& v : s.ssvs_B) ssvs.push_back(ssv_json(v));
    for (const walking::TrueSolid& solid : s.solids_B) {
      json pq = json::array();
      push_pose(pq, solid.X_BS);
      solids.push_back({{"kind", solid.kind == walking::TrueSolid::Kind::kBox ? "box" : "cylinder"},
                        {"size", {mm(solid.size.x()), mm(solid.size.y()), mm(solid.size.z())}},
                        {"p", {pq[0], pq[1], pq[2]}},
                        {"q", {pq[3], pq[4], pq[5], pq[6]}}});
    }
    segments.push_back(
        {{"name", s.name}, {"ssvs", std::move(ssvs)}, {"solids", std::move(solids)}});
  }
  d["segments"] = std::move(segments);

  json ft = json::array(), poses = json::array();
  for (const ReportFrame& f : c.frames) {
    if (f.X_WB.size() != nseg) {
      throw std::invalid_argument("write_report_html: expected " + std::to_string(nseg) +
                                  " segment poses in the frame at t = " + std::to_string(f.t) +
                                  " s, got " + std::to_string(f.X_WB.size()));
    }
    ft.push_back(std::round(f.t * 1000.0) / 1000.0);
    for (const Eigen::Isometry3d& X : f.X_WB) {
      push_pose(poses, X);
      bounds.extend(X.translation());
    }
  }
  d["frames"] = {{"t", std::move(ft)}, {"poses", std::move(poses)}};
  json paths = json::array();
  for (const auto& p : c.foot_paths_W) {
    json a = json::array();
    for (const Eigen::Vector3d& x : p) push_point(a, x);
    paths.push_back(std::move(a));
  }
  d["foot_paths"] = std::move(paths);
  d["bounds"] = {bounds.min().x(), bounds.min().y(), bounds.min().z(),
                 bounds.max().x(), bounds.max().y(), bounds.max().z()};

  json st = json::array();
  for (const double t : c.series_t) st.push_back(std::round(t * 1000.0) / 1000.0);
  d["series_t"] = std::move(st);
  d["clearance"] = series_json(c.clearance_m);
  d["feet"] = series_json(c.foot_height_m);
  // The least clearance of the first series (the true one), marked in its plot; the view opens
  // at that moment.
  if (!c.clearance_m.empty() && !c.series_t.empty()) {
    const std::vector<double>& v = c.clearance_m.front().values;
    std::size_t best = v.size();
    for (std::size_t i = 0; i < v.size() && i < c.series_t.size(); ++i) {
      if (std::isfinite(v[i]) && (best == v.size() || v[i] < v[best])) best = i;
    }
    if (best < v.size() && std::abs(v[best]) < 1e8) {
      d["clearance_mark"] = {c.series_t[best], v[best],
                             "least " + fixed(100.0 * v[best], 1, "cm") +
                                 " at t = " + fixed(c.series_t[best], 2, "s")};
      d["initial_t"] = c.series_t[best];
    }
  }
  d["summary"] = c.summary;
  d["decisions"] = c.decisions;

  // JSON inside <script>: "</" must not appear (it could close the element); "<\/" is the same
  // JSON string.
  std::string data = d.dump();
  for (std::size_t at = data.find("</"); at != std::string::npos; at = data.find("</", at + 3)) {
    data.replace(at, 2, "<\\/");
  }
  std::string page = detail::report_page_template();
  replace_once(page, "/*HURDLE_DATA*/", data);
  replace_once(page, "/*HURDLE_THREE_JS*/", detail::three_js());

  std::ofstream out(path, std::ios::binary);
  out << page;
  out.close();
  if (!out) throw std::runtime_error("write_report_html: cannot write " + path);
}

}  // namespace hurdle::pipeline
