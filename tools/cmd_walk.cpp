// `hurdle walk`: walk the simulated kinematic Lola through a scene (SSTA plans the steps, RCA
// reacts in the 2 ms cycle), check the walk against the true geometry and report it.

#include <algorithm>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "datasets/scene.hpp"
#include "geometry/bounding_box.hpp"
#include "pipeline/evaluation.hpp"
#include "pipeline/figures.hpp"
#include "pipeline/ground_truth.hpp"
#include "pipeline/obstacle_models.hpp"
#include "pipeline/report_html.hpp"
#include "tools/cli_util.hpp"
#include "tools/commands.hpp"
#include "walking/walk.hpp"

namespace hurdle::tools {

namespace {

struct WalkArgs {
  std::string scene = "flat";
  std::string out;
  std::string model = walking::default_model_dir();
  int steps = 10;
  double step_length = 0.3, step_height = 0.05, step_time = 1.0, distance = 0;
  std::string avoidance = "both";
};

int run(const WalkArgs& a) {
  namespace w = hurdle::walking;
  double distance = a.distance;
  const datasets::Scene scene = scene_of(a.scene);
  if (a.steps < 1 || a.steps > 1000) {
    throw std::invalid_argument("walk: --steps must be in [1, 1000], got " +
                                std::to_string(a.steps));
  }
  const w::RobotModel model = w::RobotModel::from_urdf_file(a.model + "/lola.urdf");
  const w::CollisionModel collision =
      w::CollisionModel::from_json_file(a.model + "/lola_collision.json", model);
  w::WalkOptions options;
  options.avoidance = w::avoidance_from_string(a.avoidance);
  options.controller = w::rca_controller_options();
  options.limits.step_height = a.step_height;
  options.limits.step_time = a.step_time;
  w::WalkLog log;
  if (scene.obstacles.empty()) {
    w::WalkCommand command = w::WalkCommand::walk_steps(
        distance > 0.0 ? distance : a.steps * a.step_length, a.step_length);
    command.step_height = a.step_height;
    command.step_time = a.step_time;
    log = w::run_walk(model, collision, {command}, options);
  } else {
    std::vector<w::Obstacle> obstacles = pipeline::obstacle_models(scene);
    if (distance <= 0.0) {
      // Past the farthest obstacle by a metre.
      double far = 0.0;
      for (const w::Obstacle& o : obstacles) {
        far = std::max(far, geometry::axis_aligned_box(o.ssvs_W).max.x());
      }
      distance = far + 1.0;
    }
    log = w::run_obstacle_walk(model, collision, distance, a.step_length, std::move(obstacles),
                               options);
  }
  // Every walk checked against the true geometry.
  const pipeline::GroundTruthReport truth =
      pipeline::check_ground_truth(scene, model, collision, log);
  pipeline::use_ground_truth(truth, log.report);
  const w::WalkReport& r = log.report;
  std::printf("walked %d footsteps in %.2f s%s%s\n", r.steps, r.duration_s,
              r.completed ? "" : ": STOPPED, ", r.stop_reason.c_str());
  for (const w::ObstaclePlan& op : log.obstacles) {
    std::printf("  obstacle %llu: %s (left %s, right %s)%s%s\n",
                static_cast<unsigned long long>(op.ids.front()), w::to_string(op.decision),
                w::to_string(op.swing[0]), w::to_string(op.swing[1]), op.reason.empty() ? "" : ": ",
                op.reason.c_str());
  }
  if (!r.reached_goal) std::printf("  stopped before the goal: %s\n", r.ssta_stop_reason.c_str());
  if (!log.obstacle_models.empty()) {
    std::printf(
        "  min clearance         %.4f m (ground truth: true link solids against the true "
        "meshes; %s at t = %.3f s), %d cycles in contact, %d collisions\n",
        r.min_clearance_m, r.closest_link.c_str(), r.closest_t, r.contact_cycles, r.collisions);
    std::printf(
        "  min SSV clearance     %.4f m (collision model against the obstacle models), "
        "%d cycles below 0\n",
        r.ssv_min_clearance_m, r.ssv_contact_cycles);
    std::printf(
        "  swing feet            left up to %.3f m, right up to %.3f m; lateral shift "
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
  std::printf(
      "  control cycle         %.1f us median, %.1f us max (%.1f us with RCA active); "
      "planning %.1f ms\n",
      r.cycle_time_us, r.cycle_time_max_us, r.rca_cycle_time_us, r.planning_time_ms);
  if (!a.out.empty()) {
    w::write_walk(log, model, a.out);
    pipeline::write_walk_figures(log, a.out);
    pipeline::write_clearance_figure(log, truth, a.out);
    pipeline::ReportOptions report;
    report.truth = &truth;
    report.title = "hurdle walk: scene " + a.scene;
    char subtitle[256];
    std::snprintf(subtitle, sizeof subtitle,
                  "avoidance %s, step length %.2f m, step time %.2f s; obstacle SSVs: the paper's "
                  "models where it has them, else enclosing ones; clearance from the ground truth",
                  a.avoidance.c_str(), a.step_length, a.step_time);
    report.subtitle = subtitle;
    pipeline::write_report_html(pipeline::from_walk(scene, model, collision, log, report),
                                a.out + "/report.html");
    std::printf("wrote %s/trajectories.csv, joints.csv, report.json, fig3.png, fig4.png, "
                "clearance.png, report.html%s\n",
                a.out.c_str(), pipeline::report_has_3d_view() ? "" : " (without 3D view: see cmake)");
  }
  // A walk that touched the true geometry is a failure whatever the controller said.
  if (r.contact_cycles > 0) return 3;
  return r.completed ? 0 : 2;
}

}  // namespace

void add_walk_command(CLI::App& app) {
  auto args = std::make_shared<WalkArgs>();
  CLI::App* cmd = app.add_subcommand(
      "walk", "Walk the simulated kinematic Lola (2 ms control cycle) and report how well it went");
  cmd->add_option("--scene", args->scene,
                  "Scene to walk through: flat, exp1, exp2, course, random:SEED, eval:SEED "
                  "(hurdle eval's scene) or a file")
      ->capture_default_str();
  cmd->add_option("--steps", args->steps, "Number of walking steps")->capture_default_str();
  cmd->add_option("--step-length", args->step_length, "Step length [m]")->capture_default_str();
  cmd->add_option("--step-height", args->step_height, "Swing height of the soles [m]")
      ->capture_default_str();
  cmd->add_option("--step-time", args->step_time, "Step time [s]")->capture_default_str();
  cmd->add_option("--distance", args->distance,
                  "Distance to walk [m] (default: --steps x --step-length on flat ground, "
                  "else a metre past the farthest obstacle)");
  cmd->add_option("--avoidance", args->avoidance, "none, ssta, rca or both")
      ->check(CLI::IsMember({"none", "ssta", "rca", "both"}))
      ->capture_default_str();
  cmd->add_option("--out", args->out,
                  "Write trajectories.csv, joints.csv, report.json, fig3.png, fig4.png, clearance.png and "
                  "report.html into this folder");
  cmd->add_option("--model", args->model, "Folder with lola.urdf and lola_collision.json")
      ->capture_default_str();
  cmd->callback([args] { run_command([&] { return run(*args); }); });
}

}  // namespace hurdle::tools
