// `hurdle run`: walk a scene with perception in the loop (or through a recorded dataset's
// perceived obstacles) and report it against the ground truth.

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <string>

#include "datasets/scene.hpp"
#include "pipeline/closed_loop.hpp"
#include "pipeline/evaluation.hpp"
#include "pipeline/figures.hpp"
#include "pipeline/report_html.hpp"
#include "tools/cli_util.hpp"
#include "tools/commands.hpp"
#include "walking/walk.hpp"

namespace hurdle::tools {

namespace {

struct RunArgs {
  std::string scene = "course";
  std::string dataset;
  std::string out = "./hurdle-out/";
  std::string avoidance = "both";
  std::string model = walking::default_model_dir();
  double camera_rate_hz = 30.0;
  double latency_ms = 50.0;
  bool measured_latency = false;
  bool exact = false;
  bool vga = false;  ///< 640x480 frames; default the Kinect's 320x240 depth mode
  bool fixed_head = false;
  unsigned seed = 1;
  double max_time_s = 0.0;
  double drop = 0.0;
  double noise_scale = 1.0;
  int burst_every = 0;
  double late = 0.0;
};

void print_stage(const char* name, const pipeline::StageTiming& s) {
  std::printf("  %-22s %8.3f ms median, %8.3f ms worst (%d)\n", name, s.median_ms, s.max_ms,
              s.count);
}

int run(const RunArgs& a) {
  const walking::RobotModel model = walking::RobotModel::from_urdf_file(a.model + "/lola.urdf");
  const walking::CollisionModel collision =
      walking::CollisionModel::from_json_file(a.model + "/lola_collision.json", model);
  pipeline::ClosedLoopOptions options;
  options.camera_rate_hz = a.camera_rate_hz;
  options.latency_s = 1e-3 * a.latency_ms;
  options.measured_latency = a.measured_latency;
  options.sensor_noise = !a.exact;
  options.gaze = !a.fixed_head;
  options.seed = a.seed;
  options.max_time_s = a.max_time_s;
  options.drop_probability = a.drop;
  options.noise_scale = a.noise_scale;
  options.burst_every = a.burst_every;
  options.late_probability = a.late;
  options.walk.avoidance = walking::avoidance_from_string(a.avoidance);
  if (!a.vga) options.use_kinect_qvga();  // the Kinect's lower depth mode

  pipeline::ClosedLoopResult r;
  datasets::Scene scene;  // the true scene, where known (a recording may have none)
  if (!a.dataset.empty()) {
    const std::filesystem::path scene_json = std::filesystem::path(a.dataset) / "scene.json";
    if (std::filesystem::exists(scene_json)) scene = datasets::load_scene(scene_json.string());
    r = pipeline::run_dataset_walk(a.dataset, model, collision, options,
                                   [](int d, int t) { progress_bar_of(d, t, "frames"); });
  } else {
    scene = scene_of(a.scene);
    r = pipeline::run_closed_loop(scene, model, collision, options, [](double t, double total) {
      progress_bar_of(t, total, "s walked", 1, false);
    });
  }

  progress_bar_end();
  // Outputs: the walk's files, its figures, and the report with the closed loop's figures.
  walking::write_walk(r.log, model, a.out);
  pipeline::write_walk_figures(r.log, a.out);
  const std::filesystem::path report_path = std::filesystem::path(a.out) / "report.json";
  std::string walk_json;
  {
    std::ifstream in(report_path);
    walk_json.assign(std::istreambuf_iterator<char>(in), {});
  }
  {
    std::ofstream out(report_path);
    out << pipeline::closed_loop_json(r, walk_json) << "\n";
    if (!out) throw std::runtime_error("cannot write " + report_path.string());
  }
  // The 3D report and the clearance plot: the true scene, the perceived SSVs the robot walked
  // among and the last frames' cloud.
  {
    pipeline::ReportOptions ro;
    if (r.truth_checked) ro.truth = &r.truth;
    for (const pipeline::PerceivedObstacle& o : r.perceived.obstacles) {
      ro.perceived_obstacles.push_back({static_cast<geometry::ObstacleId>(o.id), o.ssvs_W});
    }
    ro.perceived_points_W.reserve(r.perceived.cloud_W.size());
    for (const Eigen::Vector3f& p : r.perceived.cloud_W)
      ro.perceived_points_W.push_back(p.cast<double>());
    ro.title = "hurdle run: " + r.scene;
    ro.subtitle = r.mode + "; camera " + std::to_string(static_cast<int>(a.camera_rate_hz)) +
                  " Hz" + (a.vga ? " at 640x480" : " at 320x240") + ", avoidance " + a.avoidance +
                  "; obstacle SSVs as perceived; clearance from the ground truth";
    const pipeline::ReportContent content = pipeline::from_walk(scene, model, collision, r.log, ro);
    write_report_html(content, (std::filesystem::path(a.out) / "report.html").string());
    if (r.truth_checked) pipeline::write_clearance_figure(r.log, r.truth, a.out);
  }

  const walking::WalkReport& w = r.log.report;
  std::printf("%s '%s': walked %d footsteps in %.2f s%s%s\n", r.mode.c_str(), r.scene.c_str(),
              w.steps, w.duration_s, w.completed ? "" : ": STOPPED, ", w.stop_reason.c_str());
  if (!w.reached_goal) std::printf("  stopped before the goal: %s\n", w.ssta_stop_reason.c_str());
  std::printf("  frames                 %d perceived, %d dropped; %d updates late\n", r.frames,
              r.frames_dropped, r.updates_late);
  if (r.frames_burst > 0 || r.frames_blank > 0) {
    std::printf("  faults                 %d frames with flying-pixel bursts, %d blank\n",
                r.frames_burst, r.frames_blank);
  }
  for (const pipeline::DecisionComparison& d : r.decisions) {
    std::printf(
        "  obstacle %-3d perceived %-3lld %s | true: %s%s\n", d.scene_id, d.perceived_id,
        d.perceived.c_str(), d.truth.c_str(),
        d.same ? (d.same_swings ? "" : "  (same decision, other swings)") : "  (DIFFERENT)");
  }
  if (r.truth_checked) {
    std::printf(
        "  min clearance          %.4f m (ground truth; %s at t = %.3f s), %d cycles in "
        "contact, %d collisions\n",
        w.min_clearance_m, w.closest_link.c_str(), w.closest_t, w.contact_cycles, w.collisions);
    std::printf("  min floor clearance    %.4f m (swing solids; %s at t = %.3f s)\n",
                w.min_floor_clearance_m, r.truth.closest_floor.link.c_str(),
                r.truth.closest_floor.t);
  } else {
    std::printf("  no true scene (recording without scene.json): SSV clearance %.4f m\n",
                w.ssv_min_clearance_m);
  }
  std::printf("  min SSV clearance      %.4f m (collision model against the perceived SSVs)\n",
              w.ssv_min_clearance_m);
  print_stage("render", r.render);
  print_stage("perception", r.perception);
  print_stage("SSTA re-plan", r.replan);
  print_stage("control cycle", r.control);
  std::printf("  simulated %.2f s in %.2f s wall: %.2fx real time\n", r.sim_time_s, r.wall_time_s,
              r.real_time_factor);
  std::printf("wrote %s: report.json, trajectories.csv, joints.csv, fig3.png, fig4.png%s\n",
              a.out.c_str(), r.truth_checked ? ", clearance.png" : "");
  std::printf("report: %s\n",
              std::filesystem::absolute(std::filesystem::path(a.out) / "report.html").c_str());
  if (r.truth_checked && w.contact_cycles > 0) return 3;
  return w.completed ? 0 : 2;
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand(
      "run",
      "Closed loop: the head camera's depth frames (Embree + Kinect model) through perception "
      "into the walk (SSTA re-plans, RCA reacts), checked against the ground truth");
  cmd->add_option("--scene", args->scene,
                  "Scene: flat, exp1, exp2, course, random:SEED, eval:SEED (hurdle eval's scene) "
                  "or a scene file")
      ->capture_default_str();
  cmd->add_option("--dataset", args->dataset,
                  "Perceive this recorded TUM-layout dataset (with poses, e.g. from hurdle "
                  "synth) instead, then walk through what it saw (open loop)");
  cmd->add_option("--out", args->out, "Output folder")->capture_default_str();
  cmd->add_option("--camera-rate", args->camera_rate_hz, "Frames per second [Hz]")
      ->capture_default_str();
  cmd->add_option("--latency-ms", args->latency_ms,
                  "From a frame to its environment update reaching the walk [ms]")
      ->capture_default_str();
  cmd->add_flag("--measured-latency", args->measured_latency,
                "Use each frame's measured perception time as its latency");
  cmd->add_option("--avoidance", args->avoidance, "none, ssta, rca or both")
      ->check(CLI::IsMember({"none", "ssta", "rca", "both"}))
      ->capture_default_str();
  cmd->add_flag("--exact", args->exact, "Exact renders (no Kinect sensor model)");
  cmd->add_flag("--fixed-head", args->fixed_head,
                "Hold the head at its tilt (no gaze: the head does not look down at obstacles "
                "near the robot)");
  cmd->add_flag("--vga", args->vga,
                "Render 640x480 depth frames (default 320x240, the Kinect's lower depth mode: at "
                "640x480 and 30 Hz the course's prism is touched, see docs/closed-loop.md)");
  cmd->add_option("--seed", args->seed, "Seed of the sensor model")->capture_default_str();
  cmd->add_option("--max-time", args->max_time_s, "Stop after this walk time [s] (0: all)")
      ->capture_default_str();
  cmd->add_option("--drop", args->drop, "Fault: drop each frame with this probability")
      ->capture_default_str();
  cmd->add_option("--noise-scale", args->noise_scale,
                  "Fault: the sensor model's depth noise times this")
      ->capture_default_str();
  cmd->add_option("--burst-every", args->burst_every,
                  "Fault: every N-th frame has 5 % flying pixels at random depths (0: none)")
      ->capture_default_str();
  cmd->add_option("--late", args->late,
                  "Fault: each environment update arrives 0.3 s late with this probability")
      ->capture_default_str();
  cmd->add_option("--model", args->model, "Folder with lola.urdf and lola_collision.json")
      ->capture_default_str();
  cmd->callback([args] { run_command([&] { return run(*args); }); });
}

}  // namespace hurdle::tools
