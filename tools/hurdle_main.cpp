// The hurdle command-line tool: one subcommand per file (cmd_*.cpp, declared in commands.hpp).

#include <exception>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "tools/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "hurdle: see obstacles in depth frames and walk a biped over and around them in real time"};
  app.set_version_flag("--version", std::string("hurdle ") + HURDLE_VERSION);
  app.require_subcommand(0, 1);
  app.footer(
      "Benchmarks: build/tools/bench/hurdle_bench_<module>.");

  hurdle::tools::add_synth_command(app);
  hurdle::tools::add_perceive_command(app);
  hurdle::tools::add_walk_command(app);
  hurdle::tools::add_eval_command(app);

  hurdle::tools::add_run_command(app);

  // A subcommand runs from its callback inside parse() and ends it with CLI::RuntimeError
  // carrying its exit code (tools/cli_util.hpp).
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "hurdle: " << e.what() << "\n";
    return 1;
  }
  std::cout << app.help();
  return 0;
}
