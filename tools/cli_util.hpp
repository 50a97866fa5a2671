#pragma once

// Helpers shared by the hurdle tool's subcommands (cmd_*.cpp).

#include <functional>
#include <string>
#include <utility>

#include "datasets/scene.hpp"

namespace hurdle::tools {

/// A one-line progress bar on stderr: `done` of `total` `unit`s, shown with `decimals`
/// decimals; ends the line once done reaches total if `end_at_total` (else progress_bar_end
/// does: a total that is an estimate).
void progress_bar_of(double done, double total, const char* unit, int decimals = 0,
                     bool end_at_total = true);

/// Ends a progress bar's line that has not reached its total (a run that stopped early).
void progress_bar_end();

/// progress_bar_of(done, total, "frames").
void progress_bar(int done, int total);

/// Parses "K/N" with 0 <= K < N; throws std::invalid_argument naming --shard otherwise.
std::pair<int, int> parse_shard(const std::string& s);

/// The seed of a scene name "eval:SEED" (`digits` is what follows "eval:", `name` the whole
/// name for the message); throws std::invalid_argument unless it is 1 to 9 decimal digits.
unsigned parse_seed(const std::string& digits, const std::string& name);

/// The scene a --scene option names: "eval:SEED" is the evaluation suite's scene of that seed
/// (hurdle eval's rows), anything else a built-in scene or a scene file (datasets::load_scene).
datasets::Scene scene_of(const std::string& name);

/// Runs a subcommand's body from its CLI11 callback and ends parsing with CLI::RuntimeError
/// carrying its exit code, which CLI::App::exit returns without printing. An exception from
/// `body` is printed as "hurdle: <what>" on stderr, exit code 1.
[[noreturn]] void run_command(const std::function<int()>& body);

}  // namespace hurdle::tools
