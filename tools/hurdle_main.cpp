// The hurdle command-line tool. Subcommands arrive with the modules that implement them.

#include <iostream>

#include <CLI/CLI.hpp>

int main(int argc, char** argv) {
  CLI::App app{
      "hurdle: see obstacles in depth frames and walk a biped over and around them in real time"};
  app.set_version_flag("--version", std::string("hurdle ") + HURDLE_VERSION);
  app.require_subcommand(0, 1);
  app.footer(
      "Subcommands (synth, perceive, walk, run) arrive with the datasets, perception and walking "
      "modules.\nBenchmarks: build/tools/bench/hurdle_bench_<module>.");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (argc == 1) {
    std::cout << app.help();
  }
  return 0;
}
