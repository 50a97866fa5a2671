#include "pipeline/evaluation.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "geometry/bounding_box.hpp"
#include "geometry/tessellation.hpp"
#include "pipeline/figures.hpp"
#include "pipeline/ground_truth.hpp"

namespace hurdle::pipeline {

namespace {

using datasets::Scene;
using datasets::SceneObstacle;
using datasets::ShapeKind;
using Eigen::Vector3d;
using nlohmann::json;

// An irregular closed "rock": a coarse geodesic sphere with seeded radial bumps, scaled to
// `size` (depth, width, height) and standing on O's xy plane.
geometry::TriangleMesh rock_mesh(const Vector3d& size, std::mt19937& rng) {
  geometry::TriangleMesh m = geometry::tessellate(geometry::Ssv::point({0, 0, 0}, 1.0), 0.02).mesh;
  std::uniform_real_distribution<double> bump(0.7, 1.0);
  for (Vector3d& v : m.vertices) v *= bump(rng);
  double zmin = 1e9;
  for (Vector3d& v : m.vertices) {
    v = v.cwiseProduct(0.5 * size);
    zmin = std::min(zmin, v.z());
  }
  for (Vector3d& v : m.vertices) v.z() -= zmin;
  return m;
}

// The shape's true extent across the walk (W's y) and its height, from its surface in W.
geometry::AxisAlignedBox true_aabb(const SceneObstacle& o) {
  geometry::AxisAlignedBox b;
  b.min = Vector3d::Constant(1e18);
  b.max = Vector3d::Constant(-1e18);
  for (const Vector3d& v : o.mesh_W(0.0).vertices) {
    b.min = b.min.cwiseMin(v);
    b.max = b.max.cwiseMax(v);
  }
  return b;
}

// The obstacle's true axis-aligned box in W as its eight corners, point-SSVs of radius
// `margin`. SSTA judges an obstacle by its footprint's axis-aligned rectangle in W and its top
// (walking/ssta.cpp), so this is the true shape as SSTA sees it, grown by `margin`.
walking::Obstacle true_obstacle(const SceneObstacle& o, double margin) {
  walking::Obstacle w;
  w.id = static_cast<geometry::ObstacleId>(o.id);
  const geometry::AxisAlignedBox b = true_aabb(o);
  for (int i = 0; i < 8; ++i) {
    const Vector3d c((i & 1) ? b.max.x() : b.min.x(), (i & 2) ? b.max.y() : b.min.y(),
                     (i & 4) ? b.max.z() : b.min.z());
    w.ssvs_W.push_back(geometry::Ssv::point(c, margin));
  }
  return w;
}

double walk_distance(const Scene& scene) {
  double far = 0.0;
  for (const SceneObstacle& o : scene.obstacles) far = std::max(far, true_aabb(o).max.x());
  return far + 1.0;
}

walking::WalkOptions walk_options(const EvalOptions& options) {
  walking::WalkOptions w;
  w.avoidance = options.avoidance;
  w.controller = walking::rca_controller_options();
  return w;
}

}  // namespace

Scene evaluation_scene(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto log_uniform = [&](double lo, double hi) {
    return std::exp(std::log(lo) + u(rng) * (std::log(hi) - std::log(lo)));
  };
  Scene s;
  s.name = "eval:" + std::to_string(seed);
  const int n = 1 + static_cast<int>(u(rng) * 3);
  double x = 1.0;
  for (int i = 0; i < n; ++i) {
    SceneObstacle o;
    o.id = i + 1;
    o.shape.kind = static_cast<ShapeKind>(static_cast<int>(u(rng) * 5) % 5);
    const double height = log_uniform(0.03, 0.45);
    Vector3d& size = o.shape.size;
    switch (o.shape.kind) {
      case ShapeKind::kBox:
      case ShapeKind::kPrism:
        size = {log_uniform(0.04, 0.35), log_uniform(0.06, 0.9), height};
        break;
      case ShapeKind::kCylinder:
        size = {log_uniform(0.03, 0.2), 0.0, height};
        size.y() = size.x();
        break;
      case ShapeKind::kSphere:
        size = Vector3d::Constant(std::min(0.5 * height, 0.25));
        break;
      case ShapeKind::kMesh:
        size = {log_uniform(0.06, 0.35), log_uniform(0.06, 0.6), height};
        break;
    }
    o.shape.mesh_O = o.shape.kind == ShapeKind::kMesh ? rock_mesh(size, rng)
                                                      : datasets::shape_mesh(o.shape.kind, size);
    const double yaw = u(rng) < 0.5 ? 0.0 : -0.6 + 1.2 * u(rng);
    const double y = -0.45 + 0.9 * u(rng);
    x += 0.3 + 0.9 * u(rng);
    o.X_WO = Eigen::Isometry3d::Identity();
    o.X_WO.linear() = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
    o.X_WO.translation() = Vector3d(x, y, 0.0);
    x += 0.3;
    s.obstacles.push_back(std::move(o));
  }
  return s;
}

PassableLabel label_passable(const Scene& scene, double distance, double step_length,
                             const walking::StepLimits& limits, const walking::SstaOptions& options,
                             double margin) {
  const auto plan = [&](double grow) {
    std::vector<walking::Obstacle> truth;
    for (const SceneObstacle& o : scene.obstacles) truth.push_back(true_obstacle(o, grow));
    return walking::plan_ssta(0.0, distance, step_length, truth, limits, options);
  };
  const walking::SstaPlan exact = plan(0.0);
  if (exact.stops_early) return {Label::kImpassable, exact.stop_reason};
  const walking::SstaPlan grown = plan(margin);
  if (grown.stops_early) {
    return {Label::kMarginal,
            "within " + std::to_string(margin) + " m of a limit: " + grown.stop_reason};
  }
  return {Label::kPassable, ""};
}

const char* to_string(Label l) {
  switch (l) {
    case Label::kPassable:
      return "passable";
    case Label::kMarginal:
      return "marginal";
    case Label::kImpassable:
      return "impassable";
  }
  return "?";
}

const char* to_string(Outcome o) {
  switch (o) {
    case Outcome::kCrossed:
      return "crossed";
    case Outcome::kStoppedSafely:
      return "stopped_safely";
    case Outcome::kCollided:
      return "collided";
    case Outcome::kFailed:
      return "failed";
  }
  return "?";
}

namespace {

Outcome outcome_from_string(const std::string& s, const std::string& source) {
  for (Outcome o :
       {Outcome::kCrossed, Outcome::kStoppedSafely, Outcome::kCollided, Outcome::kFailed}) {
    if (s == to_string(o)) return o;
  }
  throw std::invalid_argument(source + ": outcome '" + s +
                              "': expected crossed, stopped_safely, collided or failed");
}

}  // namespace

void EvalOptions::validate() const {
  if (count < 0 || count > 10'000'000) {
    throw std::invalid_argument("EvalOptions: count must be in [0, 1e7], got " +
                                std::to_string(count));
  }
  if (jobs < 0) {
    throw std::invalid_argument("EvalOptions: jobs must be >= 0, got " + std::to_string(jobs));
  }
  if (shards < 1 || shard < 0 || shard >= shards) {
    throw std::invalid_argument("EvalOptions: shard K/N needs 0 <= K < N, got " +
                                std::to_string(shard) + "/" + std::to_string(shards));
  }
  if (!(step_length >= 0.05 && step_length <= 0.45)) {
    throw std::invalid_argument("EvalOptions: step_length must be in [0.05, 0.45] m, got " +
                                std::to_string(step_length));
  }
}

ClosedLoopOptions EvalOptions::default_closed_loop() {
  ClosedLoopOptions o;
  o.camera_rate_hz = 15.0;
  o.use_kinect_qvga();
  return o;
}

void EvalSummary::recount() {
  scenes = static_cast<int>(rows.size());
  passable = marginal = impassable = crossed = stopped_safely = collided = failed =
      passable_crossed = impassable_stopped = marginal_crossed = decisions_differ = 0;
  for (const SceneResult& r : rows) {
    passable += r.label == Label::kPassable;
    marginal += r.label == Label::kMarginal;
    impassable += r.label == Label::kImpassable;
    crossed += r.outcome == Outcome::kCrossed;
    stopped_safely += r.outcome == Outcome::kStoppedSafely;
    collided += r.outcome == Outcome::kCollided;
    failed += r.outcome == Outcome::kFailed;
    passable_crossed += r.label == Label::kPassable && r.outcome == Outcome::kCrossed;
    marginal_crossed += r.label == Label::kMarginal && r.outcome == Outcome::kCrossed;
    impassable_stopped += r.label == Label::kImpassable && r.outcome == Outcome::kStoppedSafely;
    decisions_differ += !r.decisions_match;
  }
}

SceneResult evaluate_scene(const Scene& scene, unsigned seed, const walking::RobotModel& model,
                           const walking::CollisionModel& collision, const EvalOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  SceneResult r;
  r.seed = seed;
  r.obstacles = static_cast<int>(scene.obstacles.size());
  for (const SceneObstacle& o : scene.obstacles) {
    if (!r.shapes.empty()) r.shapes += ',';
    r.shapes += datasets::to_string(o.shape.kind);
    const geometry::AxisAlignedBox b = true_aabb(o);
    r.max_height_m = std::max(r.max_height_m, b.max.z());
    r.max_width_m = std::max(r.max_width_m, b.max.y() - b.min.y());
  }
  const walking::WalkOptions wo = walk_options(options);
  const double distance = walk_distance(scene);
  try {
    const PassableLabel label = label_passable(scene, distance, options.step_length, wo.limits,
                                               wo.ssta, options.label_margin);
    r.label = label.label;
    r.label_reason = label.reason;
  } catch (const std::exception& e) {
    r.label = Label::kImpassable;
    r.label_reason = std::string("the passable rule failed: ") + e.what();
    r.outcome = Outcome::kFailed;
    r.reason = r.label_reason;
    return r;
  }
  try {
    walking::WalkLog log;
    if (options.perception) {
      ClosedLoopOptions co = options.closed_loop;
      co.walk.avoidance = options.avoidance;
      co.step_length = options.step_length;
      co.distance = distance;
      co.seed = seed;
      ClosedLoopResult closed = run_closed_loop(scene, model, collision, co);
      r.frames = closed.frames;
      r.decisions_match = closed.decisions_match;
      log = std::move(closed.log);  // its report carries the ground truth's clearance
    } else {
      log = walking::run_obstacle_walk(model, collision, distance, options.step_length,
                                       obstacle_models(scene, 0.0, options.models), wo);
      use_ground_truth(check_ground_truth(scene, model, collision, log), log.report);
    }
    const walking::WalkReport& w = log.report;
    r.steps = w.steps;
    r.min_clearance_m = w.min_clearance_m;
    r.clearance_source = "ground_truth";
    r.contact_cycles = w.contact_cycles;
    r.collisions = w.collisions;
    if (w.contact_cycles > 0) {
      r.outcome = Outcome::kCollided;
      r.failing_obstacle = static_cast<long long>(w.closest_obstacle);
      r.reason = w.min_clearance_m <= 0.0
                     ? w.closest_link + " touched obstacle " + std::to_string(w.closest_obstacle) +
                           " at t = " + std::to_string(w.closest_t) + " s"
                     : "a swing solid went " + std::to_string(-w.min_floor_clearance_m) +
                           " m below the floor";
    } else if (!w.completed) {
      r.outcome = Outcome::kFailed;
      r.reason = w.stop_reason;
    } else if (!w.reached_goal) {
      r.outcome = Outcome::kStoppedSafely;
      r.reason = w.ssta_stop_reason;
      for (const walking::ObstaclePlan& op : log.obstacles) {
        if (op.decision == walking::ObstacleDecision::kTooLarge) {
          r.failing_obstacle = static_cast<long long>(op.ids.front());
          break;
        }
      }
    } else {
      r.outcome = Outcome::kCrossed;
    }
  } catch (const std::exception& e) {
    r.outcome = Outcome::kFailed;
    r.reason = std::string("the walk was rejected: ") + e.what();
  }
  r.walk_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

EvalSummary run_evaluation(const walking::RobotModel& model,
                           const walking::CollisionModel& collision, const EvalOptions& options,
                           const std::function<void(int, int)>& progress) {
  options.validate();
  std::vector<int> ks;
  for (int k = options.shard; k < options.count; k += options.shards) ks.push_back(k);
  EvalSummary summary;
  summary.rows.resize(ks.size());
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  const int total = static_cast<int>(ks.size());
  if (progress) progress(0, total);
  tbb::task_arena arena(options.jobs > 0 ? options.jobs : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(0, total, [&](int i) {
      const unsigned seed = options.seed + static_cast<unsigned>(ks[i]);
      summary.rows[i] = evaluate_scene(evaluation_scene(seed), seed, model, collision, options);
      const int d = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress(d, total);
      }
    });
  });
  summary.recount();
  return summary;
}

std::string to_json(const EvalSummary& s) {
  json rows = json::array();
  for (const SceneResult& r : s.rows) {
    rows.push_back({{"seed", r.seed},
                    {"obstacles", r.obstacles},
                    {"shapes", r.shapes},
                    {"max_height_m", r.max_height_m},
                    {"max_width_m", r.max_width_m},
                    {"label", to_string(r.label)},
                    {"label_reason", r.label_reason},
                    {"outcome", to_string(r.outcome)},
                    {"reason", r.reason},
                    {"min_clearance_m", r.min_clearance_m},
                    {"clearance_source", r.clearance_source},
                    {"contact_cycles", r.contact_cycles},
                    {"collisions", r.collisions},
                    {"steps", r.steps},
                    {"failing_obstacle", r.failing_obstacle},
                    {"walk_time_s", r.walk_time_s},
                    {"frames", r.frames},
                    {"decisions_match", r.decisions_match}});
  }
  const json j = {{"scenes", s.scenes},
                  {"passable", s.passable},
                  {"marginal", s.marginal},
                  {"impassable", s.impassable},
                  {"crossed", s.crossed},
                  {"stopped_safely", s.stopped_safely},
                  {"collided", s.collided},
                  {"failed", s.failed},
                  {"passable_crossed", s.passable_crossed},
                  {"impassable_stopped", s.impassable_stopped},
                  {"marginal_crossed", s.marginal_crossed},
                  {"decisions_differ", s.decisions_differ},
                  {"rows", rows}};
  return j.dump(1);
}

EvalSummary summary_from_json(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw std::invalid_argument(source + ": not JSON (" + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("rows") || !j["rows"].is_array()) {
    throw std::invalid_argument(source + ": expected an object with an array 'rows'");
  }
  EvalSummary s;
  int index = 0;
  for (const json& row : j["rows"]) {
    const std::string where = source + ": rows[" + std::to_string(index++) + "]";
    try {
      SceneResult r;
      r.seed = row.at("seed").get<unsigned>();
      r.obstacles = row.at("obstacles").get<int>();
      r.shapes = row.at("shapes").get<std::string>();
      r.max_height_m = row.at("max_height_m").get<double>();
      r.max_width_m = row.at("max_width_m").get<double>();
      const std::string label = row.at("label").get<std::string>();
      bool known = false;
      for (Label l : {Label::kPassable, Label::kMarginal, Label::kImpassable}) {
        if (label == to_string(l)) {
          r.label = l;
          known = true;
        }
      }
      if (!known) {
        throw std::invalid_argument("label '" + label +
                                    "': expected passable, marginal or impassable");
      }
      r.label_reason = row.at("label_reason").get<std::string>();
      r.outcome = outcome_from_string(row.at("outcome").get<std::string>(), where);
      r.reason = row.at("reason").get<std::string>();
      r.min_clearance_m = row.at("min_clearance_m").get<double>();
      r.clearance_source = row.at("clearance_source").get<std::string>();
      r.contact_cycles = row.at("contact_cycles").get<int>();
      r.collisions = row.at("collisions").get<int>();
      r.steps = row.at("steps").get<int>();
      r.failing_obstacle = row.at("failing_obstacle").get<long long>();
      r.walk_time_s = row.at("walk_time_s").get<double>();
      // Optional (summaries written before perception in the loop have neither).
      r.frames = row.value("frames", 0);
      r.decisions_match = row.value("decisions_match", true);
      s.rows.push_back(std::move(r));
    } catch (const json::exception& e) {
      throw std::invalid_argument(where + ": " + e.what());
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(where + ": " + e.what());
    }
  }
  s.recount();
  return s;
}

EvalSummary merge(const std::vector<EvalSummary>& summaries) {
  std::map<unsigned, SceneResult> by_seed;
  for (const EvalSummary& s : summaries) {
    for (const SceneResult& r : s.rows) {
      const auto [it, inserted] = by_seed.emplace(r.seed, r);
      if (!inserted && it->second.outcome != r.outcome) {
        throw std::invalid_argument("merge: scene seed " + std::to_string(r.seed) +
                                    " is in two summaries with different outcomes (" +
                                    to_string(it->second.outcome) + ", " + to_string(r.outcome) +
                                    ")");
      }
    }
  }
  EvalSummary out;
  for (auto& [seed, r] : by_seed) out.rows.push_back(std::move(r));
  out.recount();
  return out;
}

void write_summary(const EvalSummary& summary, const std::string& dir) {
  std::filesystem::create_directories(dir);
  const std::filesystem::path json_path = std::filesystem::path(dir) / "summary.json";
  {
    std::ofstream out(json_path);
    out << to_json(summary) << "\n";
    if (!out) throw std::runtime_error("cannot write " + json_path.string());
  }
  std::vector<OutcomePoint> points;
  for (const SceneResult& r : summary.rows) {
    points.push_back(
        {r.max_height_m, r.max_width_m, static_cast<int>(r.outcome), static_cast<int>(r.label)});
  }
  write_outcome_plot(points, (std::filesystem::path(dir) / "summary.png").string(),
                     "hurdle eval: " + std::to_string(summary.scenes) + " scenes, " +
                         std::to_string(summary.passable_crossed) + "/" +
                         std::to_string(summary.passable) + " passable crossed, " +
                         std::to_string(summary.collided) + " collided");
}

}  // namespace hurdle::pipeline
