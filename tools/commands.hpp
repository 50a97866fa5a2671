#pragma once

// Subcommands of the hurdle tool that live in their own files; main() (hurdle_main.cpp) adds
// each with one call.

#include <CLI/CLI.hpp>

namespace hurdle::tools {

/// `hurdle run`: the closed loop from the head camera to the feet (pipeline/closed_loop.hpp).
/// The subcommand runs from its CLI11 callback and ends parsing with CLI::RuntimeError carrying
/// its exit code (0 on success, 3 on a ground-truth collision, 1 on an error), which
/// CLI::App::exit returns without printing.
void add_run_command(CLI::App& app);

}  // namespace hurdle::tools
