// The hurdle command-line tool. Subcommands arrive with the modules that implement them.

#include <cstdio>
#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

#include "datasets/synth.hpp"

namespace {

// A one-line progress bar on stderr.
void progress_bar(int done, int total) {
  const int width = 40;
  const int filled = total > 0 ? done * width / total : width;
  std::fprintf(stderr, "\r[%.*s%*s] %d/%d frames", filled,
               "========================================", width - filled, "", done, total);
  if (done == total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "hurdle: see obstacles in depth frames and walk a biped over and around them in real time"};
  app.set_version_flag("--version", std::string("hurdle ") + HURDLE_VERSION);
  app.require_subcommand(0, 1);
  app.footer(
      "Subcommands perceive, walk and run arrive with the perception and walking modules.\n"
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
  } catch (const std::exception& e) {
    std::cerr << "hurdle: " << e.what() << "\n";
    return 1;
  }
  std::cout << app.help();
  return 0;
}
