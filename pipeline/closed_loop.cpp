#include "pipeline/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "datasets/embree_scene.hpp"
#include "datasets/io.hpp"
#include "datasets/sensor_model.hpp"
#include "geometry/check.hpp"
#include "pipeline/obstacle_models.hpp"
#include "walking/online_walk.hpp"

namespace hurdle::pipeline {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

StageTiming timing_of(std::vector<double> ms) {
  StageTiming s;
  s.count = static_cast<int>(ms.size());
  if (ms.empty()) return s;
  for (double v : ms) s.total_ms += v;
  std::sort(ms.begin(), ms.end());
  s.median_ms = ms[ms.size() / 2];
  s.max_ms = ms.back();
  return s;
}

// A metre past the farthest true obstacle point (as `hurdle eval` walks its scenes).
double walk_distance(const datasets::Scene& scene) {
  double far = 0.0;
  for (const datasets::SceneObstacle& o : scene.obstacles) {
    for (const Eigen::Vector3d& v : o.mesh_W(0.0).vertices) far = std::max(far, v.x());
  }
  return far + 1.0;
}

std::vector<walking::Obstacle> to_obstacles(const std::vector<perception::TrackedObstacle>& env) {
  std::vector<walking::Obstacle> out;
  out.reserve(env.size());
  for (const perception::TrackedObstacle& t : env) {
    if (!t.ssvs.empty()) out.push_back({t.id, t.ssvs});
  }
  return out;
}

PerceivedScene perceived_of(const perception::ObstacleTracker& tracker) {
  PerceivedScene p;
  for (const perception::TrackedObstacle& t : tracker.environment()) {
    p.obstacles.push_back({static_cast<long long>(t.id), t.kind, t.ssvs, t.box});
  }
  return p;
}

// The frame's valid points in W, about `budget` of them (every k-th valid pixel).
std::vector<Eigen::Vector3f> subsample(const datasets::Frame& f, int budget) {
  std::vector<Eigen::Vector3f> out;
  if (!f.X_WC || budget <= 0) return out;
  const std::size_t valid = f.depth.valid_count();
  if (valid == 0) return out;
  const std::size_t every = std::max<std::size_t>(1, valid / static_cast<std::size_t>(budget));
  out.reserve(valid / every + 1);
  std::size_t n = 0;
  for (int v = 0; v < f.depth.height; ++v) {
    for (int u = 0; u < f.depth.width; ++u) {
      const float z = f.depth.at(u, v);
      if (!(z > 0.0f) || n++ % every != 0) continue;
      out.push_back((*f.X_WC * datasets::back_project(f.intrinsics, u, v, z)).cast<float>());
    }
  }
  return out;
}

bool same_environment(const std::vector<walking::Obstacle>& a,
                      const std::vector<walking::Obstacle>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].id != b[i].id || a[i].ssvs_W.size() != b[i].ssvs_W.size()) return false;
    for (std::size_t k = 0; k < a[i].ssvs_W.size(); ++k) {
      const geometry::Ssv &p = a[i].ssvs_W[k], &q = b[i].ssvs_W[k];
      if (p.type() != q.type() || p.radius() != q.radius() || p.vertices() != q.vertices()) {
        return false;
      }
    }
  }
  return true;
}

// Per track, the fit of median volume among its last `window` ones. Every fit encloses the
// track's points of its frame, but the tracker's refits flicker from frame to frame between
// candidate sets (exp1's box: two slab triangle-SSVs spanning 14 cm along the walk, then one SSV
// spanning 33 cm, then two again), and SSTA's decision and footholds follow the model: the
// median drops the odd outlier either way (the least volume took a partial view of exp2's prism,
// too short behind it). The price is a lag of up to half the window when a model must grow.
class SteadyModels {
 public:
  explicit SteadyModels(int window) : window_(window) {}
  std::vector<walking::Obstacle> select(const std::vector<perception::TrackedObstacle>& env) {
    std::vector<walking::Obstacle> out;
    std::erase_if(recent_, [&](const auto& kv) {
      return std::none_of(env.begin(), env.end(),
                          [&](const perception::TrackedObstacle& t) { return t.id == kv.first; });
    });
    for (const perception::TrackedObstacle& t : env) {
      if (t.ssvs.empty()) continue;
      auto& fits = recent_[t.id];
      fits.push_back({t.volume, t.ssvs});
      while (static_cast<int>(fits.size()) > window_) fits.pop_front();
      // The median volume's fit (the lower median for an even count).
      std::vector<std::size_t> order(fits.size());
      for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
      std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return fits[a].first < fits[b].first || (fits[a].first == fits[b].first && a > b);
      });
      out.push_back({t.id, fits[order[(order.size() - 1) / 2]].second});
    }
    return out;
  }

 private:
  int window_;
  std::map<geometry::ObstacleId, std::deque<std::pair<double, std::vector<geometry::Ssv>>>> recent_;
};

// Each true obstacle SSTA plans for (on the true geometry, as `hurdle eval` models it) against
// the perceived obstacle nearest to it; perceived obstacles that match no true one are listed
// too (phantoms).
void compare_decisions(const datasets::Scene& scene, double distance, double step_length,
                       const walking::WalkOptions& walk, const walking::WalkLog& log,
                       ClosedLoopResult& r) {
  const std::vector<walking::Obstacle> truth_models =
      obstacle_models(scene, 0.0, ObstacleModelKind::kEnclosing);
  const walking::SstaPlan truth =
      walking::plan_ssta(0.0, distance, step_length, truth_models, walk.limits, walk.ssta);
  std::vector<bool> matched(log.obstacles.size(), false);
  r.decisions_match = true;
  for (const walking::ObstaclePlan& op : truth.obstacles) {
    for (geometry::ObstacleId id : op.ids) {
      DecisionComparison d;
      d.scene_id = static_cast<int>(id);
      d.truth = describe(op);
      // The true obstacle's own box (the group's for a group of one).
      const auto model = std::find_if(truth_models.begin(), truth_models.end(),
                                      [&](const walking::Obstacle& o) { return o.id == id; });
      const Eigen::Vector3d c = model != truth_models.end()
                                    ? geometry::gravity_aligned_box(model->ssvs_W).center
                                    : op.box.center;
      double best = 0.5;  // [m] a perceived box centre farther away is another obstacle
      int best_k = -1;
      for (std::size_t k = 0; k < log.obstacles.size(); ++k) {
        const double dist = (log.obstacles[k].box.center - c).head<2>().norm();
        if (dist < best) {
          best = dist;
          best_k = static_cast<int>(k);
        }
      }
      if (best_k >= 0) {
        const walking::ObstaclePlan& p = log.obstacles[best_k];
        matched[best_k] = true;
        d.perceived_id = static_cast<long long>(p.ids.front());
        d.perceived = describe(p);
        d.same = p.decision == op.decision;
        d.same_swings = d.same && p.swing == op.swing;
      }
      r.decisions_match = r.decisions_match && d.same;
      r.decisions.push_back(d);
    }
  }
  for (std::size_t k = 0; k < log.obstacles.size(); ++k) {
    if (matched[k]) continue;
    DecisionComparison d;
    d.perceived_id = static_cast<long long>(log.obstacles[k].ids.front());
    d.perceived = describe(log.obstacles[k]);
    d.truth = "no true obstacle here";
    // A true obstacle there that SSTA on the true geometry leaves alone (off the path): the
    // perceived model reached into the path.
    for (const walking::Obstacle& o : truth_models) {
      const Eigen::Vector3d c = geometry::gravity_aligned_box(o.ssvs_W).center;
      if ((log.obstacles[k].box.center - c).head<2>().norm() < 0.5) {
        d.scene_id = static_cast<int>(o.id);
        d.truth = "not in the way";
        break;
      }
    }
    d.same = false;
    r.decisions_match = false;
    r.decisions.push_back(d);
  }
}

// The walk's end: log, ground truth, decisions.
void conclude(walking::OnlineWalk& walk, const datasets::Scene* scene, double distance,
              const ClosedLoopOptions& options, const walking::RobotModel& model,
              const walking::CollisionModel& collision, ClosedLoopResult& r) {
  std::vector<double> replan_ms;
  for (const walking::ReplanRecord& rec : walk.replans()) {
    replan_ms.push_back(rec.time_ms);
    r.replans.push_back(
        {rec.t, rec.committed, rec.planned, rec.adopted, rec.adopted ? rec.stop : rec.conflict});
  }
  r.replan = timing_of(std::move(replan_ms));
  r.log = walk.finish();
  r.sim_time_s = r.log.samples.empty() ? 0.0 : r.log.samples.back().t;
  if (scene != nullptr) {
    r.truth = check_ground_truth(*scene, model, collision, r.log);
    use_ground_truth(r.truth, r.log.report);
    r.truth_checked = true;
    compare_decisions(*scene, distance, options.step_length, options.walk, r.log, r);
  }
}

}  // namespace

walking::WalkOptions ClosedLoopOptions::default_walk_options() {
  walking::WalkOptions w;
  w.avoidance = walking::Avoidance::kBoth;
  w.controller = walking::rca_controller_options();
  // Perceived models keep what the camera could not see behind an obstacle (the tracker's
  // carving): exp2's prism, 0.30 m high, is modelled 0.34 m deep and 0.345 m high, too deep to
  // step past at once; between the feet paths it is passed in steps, the legs straddling it.
  w.ssta.max_straddle_height = 0.40;
  // It waits in front of an obstacle too large to pass, marking time, 3 cm farther back (the
  // knees of lifted feet clear of RCA's reach; SstaOptions::stop_margin).
  w.ssta.stop_margin = 0.03;
  return w;
}

perception::TrackerOptions ClosedLoopOptions::default_tracker_options() {
  perception::TrackerOptions t;
  t.carve_unseen = true;
  // A new view's unseen points only where none of the last 30 views saw past them: each view's
  // dropouts around a round obstacle's outline otherwise reach far behind it, and the newest
  // view's alone kept models too deep to pass (`hurdle eval --count 100 --seed 1 --perception`:
  // 27 of 40 passable crossed with this and the box-weighted fit choice, 22 without either).
  t.carve_views = 30;
  return t;
}

perception::DetectorOptions ClosedLoopOptions::default_detector_options() {
  return perception::DetectorOptions{};
}

void ClosedLoopOptions::use_kinect_qvga() {
  intrinsics = {262.5, 262.5, 159.75, 119.75, 320, 240};
  detector.stride = 1;
}

void ClosedLoopOptions::validate() const {
  using geometry::check_in_range;
  const char* o = "ClosedLoopOptions";
  const auto at_least = [](const char* name, int v, int lo) {
    if (v < lo) {
      throw std::invalid_argument(std::string("ClosedLoopOptions: ") + name + " must be >= " +
                                  std::to_string(lo) + ", got " + std::to_string(v));
    }
  };
  check_in_range(o, "camera_rate_hz", camera_rate_hz, 0.1, 1000.0);
  check_in_range(o, "latency_s [s]", latency_s, 0.0, 10.0);
  check_in_range(o, "look_s [s]", look_s, 0.0, 60.0);
  at_least("look_frames", look_frames, 0);
  check_in_range(o, "distance [m] (<= 0: automatic)", distance, -1e4, 1e4);
  check_in_range(o, "step_length [m]", step_length, 0.01, 1.0);
  check_in_range(o, "max_time_s [s] (<= 0: the whole walk)", max_time_s, -1e6, 1e6);
  check_in_range(o, "drop_probability", drop_probability, 0.0, 1.0);
  check_in_range(o, "head_tilt [rad]", head_tilt, -1.0, 0.3);
  check_in_range(o, "gaze_below", gaze_below, 0.0, 1.0);
  check_in_range(o, "gaze_lowest_tilt [rad] (at most head_tilt)", gaze_lowest_tilt, -1.0,
                 head_tilt);
  check_in_range(o, "gaze_range [m]", gaze_range, 0.0, 10.0);
  if (wait_steps < 0 || wait_steps > 100) {
    throw std::invalid_argument("ClosedLoopOptions: wait_steps must be in [0, 100], got " +
                                std::to_string(wait_steps));
  }
  at_least("model_window", model_window, 1);
  check_in_range(o, "noise_scale", noise_scale, 0.0, 100.0);
  check_in_range(o, "burst_fraction", burst_fraction, 0.0, 1.0);
  check_in_range(o, "late_probability", late_probability, 0.0, 1.0);
  check_in_range(o, "late_s [s]", late_s, 0.0, 10.0);
  at_least("burst_every", burst_every, 0);
  at_least("blank_every", blank_every, 0);
  if (cloud_points < 0 || cloud_frames < 1) {
    throw std::invalid_argument(
        "ClosedLoopOptions: cloud_points must be >= 0 and cloud_frames "
        ">= 1, got " +
        std::to_string(cloud_points) + " and " + std::to_string(cloud_frames));
  }
  intrinsics.validate();
  walk.validate();
  detector.validate();
  tracker.validate();
}

Eigen::Isometry3d head_camera_pose(const walking::RobotModel& model,
                                   const walking::KinematicsData& kinematics) {
  // lola.urdf mounts head_camera with rpy (-90 deg - 33 deg, 0, -90 deg) on the head: its z axis
  // looks forward and 33 degrees down, x to the right, y down, which is the render's optical
  // frame already (closed_loop_test checks the axes).
  return kinematics.X_WB.at(model.body_index("head_camera"));
}

double gaze_tilt(const Eigen::Isometry3d& X_WC, double tilt_now, const datasets::Intrinsics& K,
                 std::span<const geometry::GravityAlignedBox> obstacles,
                 const ClosedLoopOptions& options) {
  constexpr double kCorridor = 0.5;  // [m] either side of the camera
  constexpr double kNearest = 0.15;  // [m] ahead of the camera, once it is over an obstacle
  const Eigen::Vector3d c = X_WC.translation();
  double ahead = std::numeric_limits<double>::infinity();
  for (const geometry::GravityAlignedBox& b : obstacles) {
    const double cs = std::cos(b.yaw), sn = std::sin(b.yaw);
    const double ex = 0.5 * (std::abs(cs * b.size.x()) + std::abs(sn * b.size.y()));
    const double ey = 0.5 * (std::abs(sn * b.size.x()) + std::abs(cs * b.size.y()));
    if (!(b.center.x() + ex > c.x() + 0.05) || b.center.x() - ex - c.x() > options.gaze_range) {
      continue;
    }
    if (std::abs(b.center.y() - c.y()) > kCorridor + ey) continue;
    ahead = std::min(ahead, std::max(b.center.x() - ex - c.x(), kNearest));
  }
  if (!std::isfinite(ahead) || !(c.z() > 0.0)) return options.head_tilt;
  // The optical axis's angle below the horizontal now, and the one that puts the aim point
  // gaze_below of the half field of view under the image centre; the head tilt turns the camera
  // about a horizontal axis, so the difference is the tilt to add.
  const double pitch_now = std::asin(std::clamp(-X_WC.linear()(2, 2), -1.0, 1.0));
  const double half_fov = std::atan2(0.5 * K.height, K.fy);
  const double want = std::atan2(c.z(), ahead) - options.gaze_below * half_fov;
  return std::min(std::max(tilt_now + pitch_now - want, options.gaze_lowest_tilt),
                  options.head_tilt);
}

std::string describe(const walking::ObstaclePlan& p) {
  std::string s = walking::to_string(p.decision);
  std::string feet;
  for (int f = 0; f < 2; ++f) {
    if (p.swing[f] == walking::SwingMode::kNone) continue;
    if (!feet.empty()) feet += ", ";
    feet += std::string(walking::name(static_cast<walking::Side>(f))) + ": " +
            walking::to_string(p.swing[f]);
  }
  if (!feet.empty()) s += " (" + feet + ")";
  if (p.passage_steps > 1) s += " in " + std::to_string(p.passage_steps) + " steps";
  return s;
}

ClosedLoopResult run_closed_loop(const datasets::Scene& scene, const walking::RobotModel& model,
                                 const walking::CollisionModel& collision,
                                 const ClosedLoopOptions& options,
                                 const std::function<void(double, double)>& progress) {
  options.validate();
  const auto wall0 = Clock::now();
  ClosedLoopResult r;
  r.scene = scene.name;
  r.mode = "closed loop";
  const double distance = options.distance > 0.0 ? options.distance : walk_distance(scene);
  walking::OnlineWalkOptions online;
  online.head_tilt = options.head_tilt;
  online.wait_steps = options.wait_steps;
  walking::OnlineWalk walk(model, collision, distance, options.step_length, options.walk, online);

  const bool moving = std::any_of(scene.obstacles.begin(), scene.obstacles.end(),
                                  [](const datasets::SceneObstacle& o) { return !o.v_W.isZero(); });
  std::optional<datasets::EmbreeScene> embree;
  embree.emplace(scene, 0.0);
  perception::DetectorOptions detector_options = options.detector;
  detector_options.keep_clouds = true;
  perception::ObstacleDetector detector(detector_options);
  perception::ObstacleTracker tracker(options.tracker);
  datasets::SensorModel sensor =
      options.sensor_noise ? datasets::SensorModel::kinect() : datasets::SensorModel::off();
  sensor.sigma_per_z2 *= options.noise_scale;
  std::mt19937 noise_rng(options.seed);
  std::mt19937 drop_rng(options.seed * 7919u + 17u);
  std::mt19937 fault_rng(options.seed * 104729u + 31u);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);

  struct Delivery {
    double t = 0.0;
    std::vector<walking::Obstacle> obstacles;
  };
  std::deque<Delivery> deliveries;
  SteadyModels steady(options.model_window);
  std::vector<walking::Obstacle> delivered;
  std::vector<double> render_ms, perception_ms, control_ms;
  std::deque<std::vector<Eigen::Vector3f>> recent_clouds;
  Eigen::Isometry3d last_X_WC = Eigen::Isometry3d::Identity();
  const double period = 1.0 / options.camera_rate_hz;
  int frame_count = 0;
  double last_delivery = -1e9;
  std::vector<float> incidence;

  // One frame at walk time t (tracker time t_track), from where the head camera is now.
  const auto capture = [&](double t, double t_track) {
    ++frame_count;
    if (options.drop_probability > 0.0 && uniform(drop_rng) < options.drop_probability) {
      ++r.frames_dropped;
      return;
    }
    datasets::Frame f;
    f.timestamp = t_track;
    f.intrinsics = options.intrinsics;
    f.X_WC = head_camera_pose(model, walk.kinematics());
    last_X_WC = *f.X_WC;
    const auto t_render = Clock::now();
    if (moving) embree.emplace(scene, std::max(0.0, t));
    f.depth = embree->render(f.intrinsics, *f.X_WC, nullptr, sensor.grazing ? &incidence : nullptr);
    sensor.apply(f.depth, incidence, f.intrinsics, noise_rng);
    if (options.burst_every > 0 && frame_count % options.burst_every == 0) {
      std::uniform_real_distribution<float> depth(static_cast<float>(sensor.min_range),
                                                  static_cast<float>(sensor.max_range));
      bool changed = false;
      for (float& z : f.depth.depth_m) {
        if (z > 0.0f && uniform(fault_rng) < options.burst_fraction) {
          z = depth(fault_rng);
          changed = true;
        }
      }
      r.frames_burst += changed;
    }
    if (options.blank_every > 0 && frame_count % options.blank_every == 0) {
      std::fill(f.depth.depth_m.begin(), f.depth.depth_m.end(), 0.0f);
      ++r.frames_blank;
    }
    render_ms.push_back(ms_since(t_render));
    const auto t_perceive = Clock::now();
    const perception::FrameObstacles seen = detector.detect(f);
    const perception::EnvironmentUpdate update = tracker.update(seen);
    const double perceive_ms = ms_since(t_perceive);
    perception_ms.push_back(perceive_ms);
    ++r.frames;
    if (!update.added.empty() || !update.changed.empty() || !update.removed.empty()) {
      std::vector<walking::Obstacle> env = steady.select(tracker.environment());
      if (!same_environment(env, delivered)) {
        double latency = options.measured_latency ? 1e-3 * perceive_ms : options.latency_s;
        if (options.late_probability > 0.0 && uniform(fault_rng) < options.late_probability) {
          latency += options.late_s;
          ++r.updates_late;
        }
        // Updates arrive in the order the frames were taken.
        last_delivery = std::max(last_delivery, t + latency);
        delivered = env;
        deliveries.push_back({last_delivery, std::move(env)});
      }
    }
    recent_clouds.push_back(subsample(f, options.cloud_points / options.cloud_frames));
    while (static_cast<int>(recent_clouds.size()) > options.cloud_frames) recent_clouds.pop_front();
  };

  // What the walk knows, and the gaze on it.
  std::vector<geometry::GravityAlignedBox> known;
  const auto deliver = [&](std::vector<walking::Obstacle> obstacles) {
    known.clear();
    for (const walking::Obstacle& o : obstacles) {
      known.push_back(geometry::gravity_aligned_box(o.ssvs_W));
    }
    walk.set_obstacles(std::move(obstacles));
  };
  const int head_joint = options.gaze ? model.joint_index("head_tilt") : -1;
  if (head_joint >= 0 && options.gaze_lowest_tilt < model.joint(head_joint).soft_lower) {
    throw std::invalid_argument(
        "ClosedLoopOptions: gaze_lowest_tilt must be within head_tilt's software limits (>= " +
        std::to_string(model.joint(head_joint).soft_lower) + " rad), got " +
        std::to_string(options.gaze_lowest_tilt));
  }
  const auto gaze = [&]() {
    if (head_joint < 0) return;
    const walking::KinematicsData& k = walk.kinematics();
    walk.look(gaze_tilt(head_camera_pose(model, k), walk.state().q[head_joint], options.intrinsics,
                        known, options));
  };

  // Planned length of the walk, for the progress bar.
  double total = walk.time();
  {
    const walking::WalkingOptions& p = options.walk.pattern;
    total = p.start_hold_time + p.start_shift_time + p.end_time;
    for (const walking::Footstep& s : walk.pending()) total += s.step_time;
  }
  if (options.max_time_s > 0.0) total = std::min(total, options.max_time_s);

  // Stand and look: at least look_s and look_frames perceived frames (dropped ones do not
  // count), each update reaching the walk before the next frame (the robot stands still), so
  // that the footsteps committed at t = 0 know what the camera saw. Then walk.
  double t_stand = 0.0;
  const double stand_limit = std::max(options.look_s, 10.0);
  for (;
       (t_stand < options.look_s - 1e-9 || r.frames < options.look_frames) && t_stand < stand_limit;
       t_stand += period) {
    capture(-stand_limit, t_stand);
    while (!deliveries.empty()) {
      deliver(std::move(deliveries.front().obstacles));
      deliveries.pop_front();
    }
  }
  last_delivery = -1e9;
  // However the environment changes, the simulation ends: at most three times the planned walk
  // and a minute (a safety net; the robot's walk is then reported as not completed).
  const double time_limit = options.max_time_s > 0.0 ? options.max_time_s : 3.0 * total + 60.0;
  bool timed_out = false;
  double next_frame = 0.0;
  int cycles = 0;
  while (true) {
    const double t = walk.time();
    if (t >= time_limit - 1e-12) {
      timed_out = options.max_time_s <= 0.0;
      break;
    }
    bool framed = false;
    for (; next_frame <= t + 1e-9; next_frame += period) {
      capture(next_frame, t_stand + next_frame);
      framed = true;
    }
    while (!deliveries.empty() && deliveries.front().t <= t + 1e-9) {
      deliver(std::move(deliveries.front().obstacles));
      deliveries.pop_front();
    }
    if (framed) gaze();
    const auto t_cycle = Clock::now();
    const bool go = walk.step();
    control_ms.push_back(ms_since(t_cycle));
    if (!go) break;
    if (progress && ++cycles % 50 == 0) progress(walk.time(), std::max(total, walk.time()));
  }
  if (progress) progress(walk.time(), walk.time());

  r.render = timing_of(std::move(render_ms));
  r.perception = timing_of(std::move(perception_ms));
  r.control = timing_of(std::move(control_ms));
  r.perceived = perceived_of(tracker);
  r.perceived.X_WC = last_X_WC;
  for (const auto& c : recent_clouds)
    r.perceived.cloud_W.insert(r.perceived.cloud_W.end(), c.begin(), c.end());
  conclude(walk, &scene, distance, options, model, collision, r);
  if (timed_out) {
    char text[160];
    std::snprintf(text, sizeof text,
                  "the walk had not ended after %.1f s of simulated time (three times the "
                  "planned %.1f s and a minute)",
                  time_limit, total);
    r.log.report.completed = false;
    r.log.report.stop_reason = text;
  }
  r.wall_time_s = 1e-3 * ms_since(wall0);
  r.real_time_factor = r.wall_time_s > 0.0 ? r.sim_time_s / r.wall_time_s : 0.0;
  return r;
}

ClosedLoopResult run_dataset_walk(const std::filesystem::path& dir,
                                  const walking::RobotModel& model,
                                  const walking::CollisionModel& collision,
                                  const ClosedLoopOptions& options,
                                  const std::function<void(int, int)>& progress) {
  options.validate();
  const auto wall0 = Clock::now();
  ClosedLoopResult r;
  r.mode =
      "recorded dataset (open loop: the walk plans on what the recording saw, every "
      "obstacle known from t = 0)";
  const datasets::FrameReader reader(dir);
  std::optional<datasets::Scene> scene;
  if (!reader.scene_json().empty()) {
    scene = datasets::parse_scene(reader.scene_json(), (dir / "scene.json").string(), dir);
  }
  r.scene = scene ? scene->name : dir.filename().string();
  perception::DetectorOptions detector_options = options.detector;
  detector_options.keep_clouds = true;
  perception::ObstacleDetector detector(detector_options);
  perception::ObstacleTracker tracker(options.tracker);
  std::vector<double> perception_ms;
  std::deque<std::vector<Eigen::Vector3f>> recent_clouds;
  const int n = static_cast<int>(reader.size());
  for (int i = 0; i < n; ++i) {
    const datasets::Frame f = reader.read(static_cast<std::size_t>(i));
    if (!f.X_WC) {
      throw std::invalid_argument("run_dataset_walk: " + dir.string() + ": frame " +
                                  std::to_string(i) +
                                  " has no camera pose (groundtruth.txt): "
                                  "expected every frame posed, as `hurdle synth` writes them");
    }
    const auto t0 = Clock::now();
    tracker.update(detector.detect(f));
    perception_ms.push_back(ms_since(t0));
    ++r.frames;
    r.perceived.X_WC = *f.X_WC;
    recent_clouds.push_back(subsample(f, options.cloud_points / options.cloud_frames));
    while (static_cast<int>(recent_clouds.size()) > options.cloud_frames) recent_clouds.pop_front();
    if (progress) progress(i + 1, n);
  }
  r.perception = timing_of(std::move(perception_ms));
  r.perceived = [&] {
    PerceivedScene p = perceived_of(tracker);
    p.X_WC = r.perceived.X_WC;
    return p;
  }();
  for (const auto& c : recent_clouds)
    r.perceived.cloud_W.insert(r.perceived.cloud_W.end(), c.begin(), c.end());

  const std::vector<walking::Obstacle> obstacles = to_obstacles(tracker.environment());
  double distance = options.distance;
  if (distance <= 0.0) {
    if (scene) {
      distance = walk_distance(*scene);
    } else {
      double far = 0.0;
      for (const walking::Obstacle& o : obstacles) {
        far = std::max(far, geometry::axis_aligned_box(o.ssvs_W).max.x());
      }
      distance = far + 1.0;
    }
  }
  walking::OnlineWalkOptions online;
  online.head_tilt = options.head_tilt;
  online.wait_steps = options.wait_steps;
  walking::OnlineWalk walk(model, collision, distance, options.step_length, options.walk, online);
  walk.set_obstacles(obstacles);
  std::vector<double> control_ms;
  while (true) {
    if (options.max_time_s > 0.0 && walk.time() >= options.max_time_s - 1e-12) break;
    const auto t0 = Clock::now();
    const bool go = walk.step();
    control_ms.push_back(ms_since(t0));
    if (!go) break;
  }
  r.control = timing_of(std::move(control_ms));
  conclude(walk, scene ? &*scene : nullptr, distance, options, model, collision, r);
  r.wall_time_s = 1e-3 * ms_since(wall0);
  r.real_time_factor = r.wall_time_s > 0.0 ? r.sim_time_s / r.wall_time_s : 0.0;
  return r;
}

std::string closed_loop_json(const ClosedLoopResult& r, const std::string& walk_report_json) {
  nlohmann::json j =
      walk_report_json.empty() ? nlohmann::json::object() : nlohmann::json::parse(walk_report_json);
  const auto stage = [](const StageTiming& s) {
    return nlohmann::json{{"count", s.count},
                          {"median_ms", s.median_ms},
                          {"max_ms", s.max_ms},
                          {"total_ms", s.total_ms}};
  };
  nlohmann::json decisions = nlohmann::json::array();
  for (const DecisionComparison& d : r.decisions) {
    decisions.push_back({{"scene_id", d.scene_id},
                         {"perceived_id", d.perceived_id},
                         {"perceived", d.perceived},
                         {"truth", d.truth},
                         {"same", d.same},
                         {"same_swings", d.same_swings}});
  }
  nlohmann::json perceived = nlohmann::json::array();
  for (const PerceivedObstacle& o : r.perceived.obstacles) {
    nlohmann::json ssvs = nlohmann::json::array();  // as hurdle perceive writes them
    for (const geometry::Ssv& s : o.ssvs_W) {
      nlohmann::json vertices = nlohmann::json::array();
      for (int i = 0; i < s.vertex_count(); ++i) {
        vertices.push_back({s.vertex(i).x(), s.vertex(i).y(), s.vertex(i).z()});
      }
      ssvs.push_back({{"type", geometry::to_string(s.type())},
                      {"vertices", std::move(vertices)},
                      {"radius", s.radius()}});
    }
    perceived.push_back({{"id", o.id},
                         {"kind", o.kind},
                         {"ssvs", std::move(ssvs)},
                         {"box",
                          {{"center", {o.box.center.x(), o.box.center.y(), o.box.center.z()}},
                           {"size", {o.box.size.x(), o.box.size.y(), o.box.size.z()}},
                           {"yaw", o.box.yaw}}}});
  }
  nlohmann::json replans = nlohmann::json::array();
  for (const ClosedLoopResult::Replan& p : r.replans) {
    replans.push_back({{"t", p.t},
                       {"committed", p.committed},
                       {"planned", p.planned},
                       {"adopted", p.adopted},
                       {"note", p.note}});
  }
  j["closed_loop"] = {{"scene", r.scene},
                      {"replans", replans},
                      {"mode", r.mode},
                      {"ground_truth_checked", r.truth_checked},
                      {"decisions_match", r.decisions_match},
                      {"decisions", decisions},
                      {"perceived_obstacles", perceived},
                      {"frames", r.frames},
                      {"frames_dropped", r.frames_dropped},
                      {"frames_burst", r.frames_burst},
                      {"frames_blank", r.frames_blank},
                      {"updates_late", r.updates_late},
                      {"sim_time_s", r.sim_time_s},
                      {"wall_time_s", r.wall_time_s},
                      {"real_time_factor", r.real_time_factor},
                      {"stages",
                       {{"render", stage(r.render)},
                        {"perception", stage(r.perception)},
                        {"ssta_replan", stage(r.replan)},
                        {"control_cycle", stage(r.control)}}}};
  return j.dump(2);
}

}  // namespace hurdle::pipeline
