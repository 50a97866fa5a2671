#pragma once

// Subcommands of the hurdle tool that live in their own files; main() (hurdle_main.cpp) adds
// each with one call.

#include <CLI/CLI.hpp>

namespace hurdle::tools {

// Each subcommand runs from its CLI11 callback and ends parsing with CLI::RuntimeError carrying
// its exit code, which CLI::App::exit returns without printing (run_command in cli_util.hpp);
// an error is printed as "hurdle: <what>" with exit code 1.

/// `hurdle synth`: render a scene along the head-camera path into a TUM-layout dataset
/// (datasets/synth.hpp). Exit code 0.
void add_synth_command(CLI::App& app);

/// `hurdle perceive`: detect obstacles, fit SSVs and track them over the frames of a dataset,
/// PCD file or depth image (perception/obstacle_detector.hpp, perception/tracker.hpp).
/// Exit code 0.
void add_perceive_command(CLI::App& app);

/// `hurdle walk`: walk the kinematic Lola through a scene with SSTA and RCA, checked against
/// the ground truth (walking/walk.hpp, pipeline/ground_truth.hpp). Exit code 0, or 2 if the
/// walk stopped.
void add_walk_command(CLI::App& app);

/// `hurdle eval`: the seeded random-scene suite, or a merge of shards' summaries
/// (pipeline/evaluation.hpp). Exit code 0, or 3 if a scene collided.
void add_eval_command(CLI::App& app);

/// `hurdle run`: the closed loop from the head camera to the feet (pipeline/closed_loop.hpp).
/// Exit code 0, 2 if the controller stopped the walk, 3 on a ground-truth collision.
void add_run_command(CLI::App& app);

}  // namespace hurdle::tools
