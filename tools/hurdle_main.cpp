// The hurdle command-line tool. Subcommands arrive with the modules that implement them.

#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <tuple>
#include <utility>
#include <iostream>

#include <CLI/CLI.hpp>

#include "datasets/io.hpp"
#include "datasets/scene.hpp"
#include "datasets/synth.hpp"
#include "perception/obstacle_detector.hpp"
#include "perception/report.hpp"
#include "perception/tracker.hpp"
#include "pipeline/evaluation.hpp"
#include "pipeline/figures.hpp"
#include "pipeline/ground_truth.hpp"
#include "pipeline/obstacle_models.hpp"
#include "geometry/bounding_box.hpp"
#include "tools/commands.hpp"
#include "walking/walk.hpp"

namespace {

// A one-line progress bar on stderr.
void progress_bar_of(int done, int total, const char* unit) {
  const int width = 40;
  const int filled = total > 0 ? done * width / total : width;
  std::fprintf(stderr, "\r[%.*s%*s] %d/%d %s", filled,
               "========================================", width - filled, "", done, total, unit);
  if (done == total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}
void progress_bar(int done, int total) { progress_bar_of(done, total, "frames"); }

// "K/N" with 0 <= K < N.
std::pair<int, int> parse_shard(const std::string& s) {
  const auto slash = s.find('/');
  try {
    if (slash != std::string::npos) {
      std::size_t a = 0, b = 0;
      const int k = std::stoi(s.substr(0, slash), &a);
      const int n = std::stoi(s.substr(slash + 1), &b);
      if (a == slash && b == s.size() - slash - 1 && n >= 1 && k >= 0 && k < n) return {k, n};
    }
  } catch (const std::exception&) {
  }
  throw std::invalid_argument("eval: --shard '" + s + "': expected K/N with 0 <= K < N, e.g. 0/4");
}

int run_eval_command(const std::string& scenes, const std::string& avoidance,
                     const hurdle::pipeline::EvalOptions& base,
                     const std::string& shard, const std::vector<std::string>& merge_dirs,
                     const std::string& out, const std::string& model_dir) {
  namespace p = hurdle::pipeline;
  p::EvalSummary summary;
  if (!merge_dirs.empty()) {
    std::vector<p::EvalSummary> parts;
    for (const std::string& d : merge_dirs) {
      const std::filesystem::path f = std::filesystem::path(d) / "summary.json";
      std::ifstream in(f);
      if (!in) throw std::runtime_error("eval --merge: cannot read " + f.string());
      const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      parts.push_back(p::summary_from_json(text, f.string()));
    }
    summary = p::merge(parts);
  } else {
    if (scenes != "random") {
      throw std::invalid_argument("eval: --scenes '" + scenes + "': expected random");
    }
    p::EvalOptions options = base;
    options.avoidance = hurdle::walking::avoidance_from_string(avoidance);
    std::tie(options.shard, options.shards) = parse_shard(shard);
    const hurdle::walking::RobotModel model =
        hurdle::walking::RobotModel::from_urdf_file(model_dir + "/lola.urdf");
    const hurdle::walking::CollisionModel collision =
        hurdle::walking::CollisionModel::from_json_file(model_dir + "/lola_collision.json", model);
    summary = p::run_evaluation(model, collision, options,
                                [](int d, int t) { progress_bar_of(d, t, "scenes"); });
  }
  p::write_summary(summary, out);
  std::printf("%d scenes: %d passable, %d marginal, %d impassable; %d crossed (%d of the "
              "passable, %d of the marginal), %d stopped safely (%d of the impassable), %d "
              "collided, %d failed\n",
              summary.scenes, summary.passable, summary.marginal, summary.impassable,
              summary.crossed, summary.passable_crossed, summary.marginal_crossed,
              summary.stopped_safely, summary.impassable_stopped, summary.collided,
              summary.failed);
  for (const p::SceneResult& r : summary.rows) {
    const bool expected =
        (r.label == p::Label::kPassable && r.outcome == p::Outcome::kCrossed) ||
        (r.label == p::Label::kImpassable && r.outcome == p::Outcome::kStoppedSafely) ||
        (r.label == p::Label::kMarginal && (r.outcome == p::Outcome::kCrossed ||
                                            r.outcome == p::Outcome::kStoppedSafely));
    if (expected) continue;
    std::printf("  seed %u (%s, %s): %s%s%s\n", r.seed, r.shapes.c_str(), p::to_string(r.label),
                p::to_string(r.outcome), r.reason.empty() ? "" : ": ", r.reason.c_str());
  }
  std::printf("wrote %s/summary.json, summary.png\n", out.c_str());
  return summary.collided > 0 ? 3 : 0;
}

unsigned parse_seed(const std::string& digits, const std::string& name) {
  if (digits.empty() || digits.size() > 9 ||
      digits.find_first_not_of("0123456789") != std::string::npos) {
    throw std::invalid_argument("scene '" + name + "': expected eval:SEED with a non-negative "
                                "integer seed");
  }
  return static_cast<unsigned>(std::stoul(digits));
}

int run_walk_command(const std::string& scene_name, int steps, double step_length,
                     double step_height, double step_time, double distance,
                     const std::string& avoidance, const std::string& out,
                     const std::string& model_dir) {
  namespace w = hurdle::walking;
  // eval:SEED is the evaluation suite's scene of that seed (hurdle eval's rows).
  const hurdle::datasets::Scene scene =
      scene_name.rfind("eval:", 0) == 0
          ? hurdle::pipeline::evaluation_scene(parse_seed(scene_name.substr(5), scene_name))
          : hurdle::datasets::load_scene(scene_name);
  if (steps < 1 || steps > 1000) {
    throw std::invalid_argument("walk: --steps must be in [1, 1000], got " + std::to_string(steps));
  }
  const w::RobotModel model = w::RobotModel::from_urdf_file(model_dir + "/lola.urdf");
  const w::CollisionModel collision =
      w::CollisionModel::from_json_file(model_dir + "/lola_collision.json", model);
  w::WalkOptions options;
  options.avoidance = w::avoidance_from_string(avoidance);
  options.controller = w::rca_controller_options();
  options.limits.step_height = step_height;
  options.limits.step_time = step_time;
  w::WalkLog log;
  if (scene.obstacles.empty()) {
    w::WalkCommand command = w::WalkCommand::walk_steps(
        distance > 0.0 ? distance : steps * step_length, step_length);
    command.step_height = step_height;
    command.step_time = step_time;
    log = w::run_walk(model, collision, {command}, options);
  } else {
    std::vector<w::Obstacle> obstacles = hurdle::pipeline::obstacle_models(scene);
    if (distance <= 0.0) {
      // Past the farthest obstacle by a metre.
      double far = 0.0;
      for (const w::Obstacle& o : obstacles) {
        far = std::max(far, hurdle::geometry::axis_aligned_box(o.ssvs_W).max.x());
      }
      distance = far + 1.0;
    }
    log = w::run_obstacle_walk(model, collision, distance, step_length, std::move(obstacles),
                               options);
  }
  // Every walk checked against the true geometry.
  const hurdle::pipeline::GroundTruthReport truth =
      hurdle::pipeline::check_ground_truth(scene, model, collision, log);
  hurdle::pipeline::use_ground_truth(truth, log.report);
  const w::WalkReport& r = log.report;
  std::printf("walked %d footsteps in %.2f s%s%s\n", r.steps, r.duration_s,
              r.completed ? "" : ": STOPPED, ", r.stop_reason.c_str());
  for (const w::ObstaclePlan& op : log.obstacles) {
    std::printf("  obstacle %llu: %s (left %s, right %s)%s%s\n",
                static_cast<unsigned long long>(op.ids.front()), w::to_string(op.decision),
                w::to_string(op.swing[0]), w::to_string(op.swing[1]),
                op.reason.empty() ? "" : ": ", op.reason.c_str());
  }
  if (!r.reached_goal) std::printf("  stopped before the goal: %s\n", r.ssta_stop_reason.c_str());
  if (!log.obstacle_models.empty()) {
    std::printf("  min clearance         %.4f m (ground truth: true link solids against the true "
                "meshes; %s at t = %.3f s), %d cycles in contact, %d collisions\n",
                r.min_clearance_m, r.closest_link.c_str(), r.closest_t, r.contact_cycles,
                r.collisions);
    std::printf("  min SSV clearance     %.4f m (collision model against the obstacle models), "
                "%d cycles below 0\n",
                r.ssv_min_clearance_m, r.ssv_contact_cycles);
    std::printf("  swing feet            left up to %.3f m, right up to %.3f m; lateral shift "
                "left %.3f m, right %.3f m\n",
                r.max_swing_height_m[0], r.max_swing_height_m[1], r.max_lateral_shift_m[0],
                r.max_lateral_shift_m[1]);
  }
  std::printf("  min floor clearance   %.4f m (swing solids; %d contact cycles in all)\n",
              r.min_floor_clearance_m, r.contact_cycles);
  std::printf("  max task error        %.3g m, %.3g rad\n", r.max_task_error_m,
              r.max_task_error_rad);
  std::printf("  min self distance     %.4f m\n", r.min_self_distance_m);
  std::printf("  min joint-limit margin %.4f rad (software limits)\n",
              r.min_joint_limit_margin_rad);
  std::printf("  min ZMP margin        %.4f m (three-mass ZMP inside the support polygon)\n",
              r.min_zmp_margin_m);
  std::printf("  min achieved ZMP margin %.4f m (multi-body ZMP of the achieved motion)\n",
              r.min_achieved_zmp_margin_m);
  std::printf("  final CoM speed       %.2g m/s\n", r.final_com_speed_mps);
  std::printf("  control cycle         %.1f us median, %.1f us max (%.1f us with RCA active); "
              "planning %.1f ms\n",
              r.cycle_time_us, r.cycle_time_max_us, r.rca_cycle_time_us, r.planning_time_ms);
  if (!out.empty()) {
    w::write_walk(log, model, out);
    hurdle::pipeline::write_walk_figures(log, out);
    std::printf("wrote %s/trajectories.csv, joints.csv, report.json, fig3.png, fig4.png\n",
                out.c_str());
  }
  return r.completed ? 0 : 2;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "hurdle: see obstacles in depth frames and walk a biped over and around them in real time"};
  app.set_version_flag("--version", std::string("hurdle ") + HURDLE_VERSION);
  app.require_subcommand(0, 1);
  app.footer(
      "Subcommand run arrives with the pipeline.\n"
      "Benchmarks: build/tools/bench/hurdle_bench_<module>.");

  hurdle::datasets::SynthOptions synth;
  std::string out, noise = "off";
  CLI::App* synth_cmd = app.add_subcommand(
      "synth", "Render a scene along the head-camera path into a TUM-layout dataset");
  synth_cmd
      ->add_option("--scene", synth.scene,
                   "Built-in scene (flat, exp1, exp2, course, random:SEED) or scene JSON file")
      ->required();
  synth_cmd->add_option("--out", out, "Dataset folder to write")->required();
  synth_cmd->add_option("--frames", synth.frames, "Number of frames")->capture_default_str();
  synth_cmd->add_option("--rate", synth.rate_hz, "Frame rate [Hz]")->capture_default_str();
  synth_cmd->add_option("--noise", noise, "Sensor model: off (exact) or kinect")
      ->check(CLI::IsMember({"off", "kinect"}))
      ->capture_default_str();
  synth_cmd->add_option("--seed", synth.seed, "Seed of the sensor noise")->capture_default_str();

  std::string perceive_input, perceive_out, perceive_ply, perceive_overlay, perceive_intrinsics;
  std::vector<double> perceive_shadows = hurdle::perception::DetectorOptions::kinect_shadows();
  CLI::App* perceive_cmd = app.add_subcommand(
      "perceive",
      "Detect obstacles and fit SSVs in a TUM dataset, PCD file or folder, or depth image");
  perceive_cmd
      ->add_option("INPUT", perceive_input,
                   "TUM-layout folder, .pcd file or folder, or 16-bit depth .png/.tiff")
      ->required();
  perceive_cmd->add_option("--out", perceive_out, "Write the results as JSON");
  perceive_cmd->add_option("--ply", perceive_ply,
                           "Write clusters and SSV meshes as PLY into this folder");
  perceive_cmd->add_option("--overlay", perceive_overlay,
                           "Write a PNG per frame (depth, clusters, unseen points, SSVs, boxes) "
                           "into this folder");
  perceive_cmd
      ->add_option("--shadow-baselines", perceive_shadows,
                   "Offsets [m] along the camera's x of the viewpoints a depth pixel needs besides "
                   "the camera (the projector; for registered depth also the depth camera), "
                   "comma-separated; 0: no shadow test")
      ->delimiter(',')
      ->capture_default_str();
  perceive_cmd->add_option("--intrinsics", perceive_intrinsics,
                           "PCL grabber intrinsics XML (for a depth image)");

  std::string walk_scene = "flat", walk_out, walk_model = hurdle::walking::default_model_dir();
  int walk_steps = 10;
  double walk_step_length = 0.3, walk_step_height = 0.05, walk_step_time = 1.0, walk_distance = 0;
  std::string walk_avoidance = "both";
  CLI::App* walk_cmd = app.add_subcommand(
      "walk", "Walk the simulated kinematic Lola (2 ms control cycle) and report how well it went");
  walk_cmd->add_option("--scene", walk_scene,
                       "Scene to walk through: flat, exp1, exp2, course, random:SEED, eval:SEED (hurdle eval's scene) or a file")
      ->capture_default_str();
  walk_cmd->add_option("--steps", walk_steps, "Number of walking steps")->capture_default_str();
  walk_cmd->add_option("--step-length", walk_step_length, "Step length [m]")->capture_default_str();
  walk_cmd->add_option("--step-height", walk_step_height, "Swing height of the soles [m]")
      ->capture_default_str();
  walk_cmd->add_option("--step-time", walk_step_time, "Step time [s]")->capture_default_str();
  walk_cmd->add_option("--distance", walk_distance,
                       "Distance to walk [m] (default: --steps x --step-length on flat ground, "
                       "else a metre past the farthest obstacle)");
  walk_cmd->add_option("--avoidance", walk_avoidance, "none, ssta, rca or both")
      ->check(CLI::IsMember({"none", "ssta", "rca", "both"}))
      ->capture_default_str();
  walk_cmd->add_option("--out", walk_out,
                       "Write trajectories.csv, joints.csv and report.json into this folder");
  walk_cmd->add_option("--model", walk_model, "Folder with lola.urdf and lola_collision.json")
      ->capture_default_str();

  hurdle::pipeline::EvalOptions eval_options;
  std::string eval_scenes = "random", eval_shard = "0/1", eval_out = "hurdle-eval",
              eval_model = hurdle::walking::default_model_dir();
  std::vector<std::string> eval_merge;
  std::string eval_avoidance = "both";
  CLI::App* eval_cmd = app.add_subcommand(
      "eval",
      "Walk a seeded suite of random scenes (each labelled passable or not from its true "
      "geometry) and count crossed, stopped safely and collided; or merge shards' summaries");
  eval_cmd->add_option("--scenes", eval_scenes, "Scene suite: random")->capture_default_str();
  eval_cmd->add_option("--count", eval_options.count, "Scenes in the suite")->capture_default_str();
  eval_cmd->add_option("--seed", eval_options.seed, "Seed of the first scene (scene k: seed + k)")
      ->capture_default_str();
  eval_cmd->add_option("--jobs", eval_options.jobs, "Parallel walks (0: one per hardware thread)")
      ->capture_default_str();
  eval_cmd->add_option("--shard", eval_shard,
                       "Run only slice K of N (K/N, 0 <= K < N: scenes k with k % N == K), e.g. "
                       "--shard $SLURM_ARRAY_TASK_ID/N with --array=0-(N-1)")
      ->capture_default_str();
  eval_cmd->add_option("--avoidance", eval_avoidance, "none, ssta, rca or both")
      ->check(CLI::IsMember({"none", "ssta", "rca", "both"}))
      ->capture_default_str();
  eval_cmd->add_option("--merge", eval_merge,
                       "Join the summary.json of these folders (shards) instead of walking")
      ->expected(1, -1);
  eval_cmd->add_option("--out", eval_out, "Folder for summary.json and summary.png")
      ->capture_default_str();
  eval_cmd->add_option("--model", eval_model, "Folder with lola.urdf and lola_collision.json")
      ->capture_default_str();

  hurdle::tools::add_run_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*synth_cmd) {
      synth.out = out;
      synth.noise = noise == "kinect";
      const auto s = hurdle::datasets::synthesize(synth, progress_bar);
      std::cout << "wrote " << s.frames << " frames of scene '" << s.scene_name << "' ("
                << s.obstacles << " obstacles, " << synth.intrinsics.width << "x"
                << synth.intrinsics.height << ", noise " << noise << ", "
                << (s.frames > 0 ? 100.0 * static_cast<double>(s.valid_pixels) /
                                       (static_cast<double>(s.frames) * synth.intrinsics.width *
                                        synth.intrinsics.height)
                                 : 0.0)
                << " % valid pixels) to " << out
                << ": depth/*.png, depth.txt, groundtruth.txt, camera.json, scene.json\n";
      return 0;
    }
    if (*perceive_cmd) {
      const hurdle::datasets::FrameReader frames(perceive_input, perceive_intrinsics);
      hurdle::perception::DetectorOptions options;
      options.keep_clouds = true;  // the tracker merges views
      options.shadow_baselines.clear();
      for (const double b : perceive_shadows) {
        if (b != 0.0) options.shadow_baselines.push_back(b);
      }
      hurdle::perception::ObstacleDetector detector(options);
      hurdle::perception::TrackerOptions tracker_options;
      tracker_options.fit = options.fit_options();  // one fitting recipe for both
      hurdle::perception::ObstacleTracker tracker(tracker_options);
      std::vector<hurdle::perception::FrameObstacles> results;
      int ply_files = 0;
      if (!perceive_overlay.empty()) std::filesystem::create_directories(perceive_overlay);
      for (std::size_t i = 0; i < frames.size(); ++i) {
        const hurdle::datasets::Frame frame = frames.read(i);
        hurdle::perception::FrameObstacles r = detector.detect(frame);
        const auto update = tracker.update(r);
        std::printf(
            "frame %zu  t=%.3f s  floor %s  %zu obstacles  environment +%zu ~%zu -%zu%s%s\n", i,
            r.timestamp, r.floor.found ? "found" : "not found", r.obstacles.size(),
            update.added.size(), update.changed.size(), update.removed.size(),
            r.note.empty() ? "" : "  ", r.note.c_str());
        for (std::size_t k = 0; k < r.obstacles.size(); ++k) {
          const auto& ob = r.obstacles[k];
          std::printf(
              "  %2zu  %-8s %6d pts  height %.3f m  size %.3f x %.3f m  yaw %+.2f  at (%.2f, "
              "%.2f)\n",
              k + 1, ob.kind, ob.points, ob.box.top(), ob.box.size.x(), ob.box.size.y(), ob.box.yaw,
              ob.box.center.x(), ob.box.center.y());
        }
        if (!perceive_ply.empty()) {
          ply_files += hurdle::perception::write_ply_files(perceive_ply, static_cast<int>(i), r);
        }
        if (!perceive_overlay.empty()) {
          hurdle::perception::write_overlay_png(
              std::filesystem::path(perceive_overlay) / ("frame_" + std::to_string(i) + ".png"),
              frame, r);
        }
        // Kept for the JSON only (without the clouds, which it does not need): without --out
        // the memory stays flat however many frames there are.
        if (!perceive_out.empty()) {
          for (auto& ob : r.obstacles) {
            std::vector<Eigen::Vector3d>().swap(ob.cloud);
            std::vector<Eigen::Vector3d>().swap(ob.strip);
            std::vector<Eigen::Vector3d>().swap(ob.unseen);
          }
          results.push_back(std::move(r));
        }
      }
      const auto environment = tracker.environment();
      std::printf("environment: %zu tracked obstacles\n", environment.size());
      for (const auto& t : environment) {
        std::printf(
            "  id %-3llu %6d pts  seen %3d frames  height %.3f m  size %.3f x %.3f m  at (%.2f, "
            "%.2f)  v %.2f m/s\n",
            static_cast<unsigned long long>(t.id), t.points, t.hits, t.box.top(), t.box.size.x(),
            t.box.size.y(), t.box.center.x(), t.box.center.y(), t.velocity.norm());
      }
      if (!perceive_out.empty()) {
        std::ofstream out(perceive_out);
        out << hurdle::perception::to_json(results, &environment) << "\n";
        if (!out) throw std::runtime_error("cannot write '" + perceive_out + "'");
        std::printf("wrote %s\n", perceive_out.c_str());
      }
      if (ply_files > 0) std::printf("wrote %d PLY files to %s\n", ply_files, perceive_ply.c_str());
      return 0;
    }
    if (*eval_cmd)
      return run_eval_command(eval_scenes, eval_avoidance, eval_options, eval_shard, eval_merge, eval_out,
                              eval_model);
    if (*walk_cmd)
      return run_walk_command(walk_scene, walk_steps, walk_step_length, walk_step_height,
                              walk_step_time, walk_distance, walk_avoidance, walk_out, walk_model);
  } catch (const std::exception& e) {
    std::cerr << "hurdle: " << e.what() << "\n";
    return 1;
  }
  std::cout << app.help();
  return 0;
}
