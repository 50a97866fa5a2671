// `hurdle eval`: walk a seeded suite of random scenes, each labelled from its true geometry,
// and count the outcomes; or merge the summaries of shards.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "pipeline/evaluation.hpp"
#include "tools/cli_util.hpp"
#include "tools/commands.hpp"
#include "walking/walk.hpp"

namespace hurdle::tools {

namespace {

struct EvalArgs {
  pipeline::EvalOptions options;
  std::string scenes = "random", shard = "0/1", out = "hurdle-eval",
              model = walking::default_model_dir();
  std::vector<std::string> merge;
  std::string avoidance = "both";
};

int run(const EvalArgs& a) {
  namespace p = hurdle::pipeline;
  p::EvalSummary summary;
  if (!a.merge.empty()) {
    std::vector<p::EvalSummary> parts;
    for (const std::string& d : a.merge) {
      const std::filesystem::path f = std::filesystem::path(d) / "summary.json";
      std::ifstream in(f);
      if (!in) throw std::runtime_error("eval --merge: cannot read " + f.string());
      const std::string text((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
      parts.push_back(p::summary_from_json(text, f.string()));
    }
    summary = p::merge(parts);
  } else {
    if (a.scenes != "random") {
      throw std::invalid_argument("eval: --scenes '" + a.scenes + "': expected random");
    }
    p::EvalOptions options = a.options;
    options.avoidance = walking::avoidance_from_string(a.avoidance);
    std::tie(options.shard, options.shards) = parse_shard(a.shard);
    const walking::RobotModel model = walking::RobotModel::from_urdf_file(a.model + "/lola.urdf");
    const walking::CollisionModel collision =
        walking::CollisionModel::from_json_file(a.model + "/lola_collision.json", model);
    summary = p::run_evaluation(model, collision, options,
                                [](int d, int t) { progress_bar_of(d, t, "scenes"); });
  }
  p::write_summary(summary, a.out);
  std::printf(
      "%d scenes: %d passable, %d marginal, %d impassable; %d crossed (%d of the "
      "passable, %d of the marginal), %d stopped safely (%d of the impassable), %d "
      "collided, %d failed\n",
      summary.scenes, summary.passable, summary.marginal, summary.impassable, summary.crossed,
      summary.passable_crossed, summary.marginal_crossed, summary.stopped_safely,
      summary.impassable_stopped, summary.collided, summary.failed);
  if (a.options.perception) {
    std::printf(
        "  with perception in the loop: %d scenes where an SSTA decision differed from "
        "the one on the true geometry\n",
        summary.decisions_differ);
  }
  for (const p::SceneResult& r : summary.rows) {
    const bool expected =
        (r.label == p::Label::kPassable && r.outcome == p::Outcome::kCrossed) ||
        (r.label == p::Label::kImpassable && r.outcome == p::Outcome::kStoppedSafely) ||
        (r.label == p::Label::kMarginal &&
         (r.outcome == p::Outcome::kCrossed || r.outcome == p::Outcome::kStoppedSafely));
    if (expected) continue;
    std::printf("  seed %u (%s, %s): %s%s%s\n", r.seed, r.shapes.c_str(), p::to_string(r.label),
                p::to_string(r.outcome), r.reason.empty() ? "" : ": ", r.reason.c_str());
  }
  std::printf("wrote %s/summary.json, summary.png\n", a.out.c_str());
  return summary.collided > 0 ? 3 : 0;
}

}  // namespace

void add_eval_command(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand(
      "eval",
      "Walk a seeded suite of random scenes (each labelled passable or not from its true "
      "geometry) and count crossed, stopped safely and collided; or merge shards' summaries");
  cmd->add_option("--scenes", args->scenes, "Scene suite: random")->capture_default_str();
  cmd->add_option("--count", args->options.count, "Scenes in the suite")->capture_default_str();
  cmd->add_option("--seed", args->options.seed, "Seed of the first scene (scene k: seed + k)")
      ->capture_default_str();
  cmd->add_option("--jobs", args->options.jobs, "Parallel walks (0: one per hardware thread)")
      ->capture_default_str();
  cmd->add_option("--shard", args->shard,
                  "Run only slice K of N (K/N, 0 <= K < N: scenes k with k % N == K), e.g. "
                  "--shard $SLURM_ARRAY_TASK_ID/N with --array=0-(N-1)")
      ->capture_default_str();
  cmd->add_option("--avoidance", args->avoidance, "none, ssta, rca or both")
      ->check(CLI::IsMember({"none", "ssta", "rca", "both"}))
      ->capture_default_str();
  cmd->add_flag("--perception", args->options.perception,
                "Walk each scene with perception in the loop (head camera at 320x240 and 15 Hz, "
                "as hurdle run) instead of among models of the true obstacles");
  cmd->add_option("--camera-rate", args->options.closed_loop.camera_rate_hz,
                  "With --perception: frames per second [Hz]")
      ->capture_default_str();
  cmd->add_option("--merge", args->merge,
                  "Join the summary.json of these folders (shards) instead of walking")
      ->expected(1, -1);
  cmd->add_option("--out", args->out, "Folder for summary.json and summary.png")
      ->capture_default_str();
  cmd->add_option("--model", args->model, "Folder with lola.urdf and lola_collision.json")
      ->capture_default_str();
  cmd->callback([args] { run_command([&] { return run(*args); }); });
}

}  // namespace hurdle::tools
