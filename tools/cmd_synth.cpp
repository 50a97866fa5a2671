// `hurdle synth`: render a scene along the head-camera path into a TUM-layout dataset.

#include <iostream>
#include <memory>
#include <string>

#include "datasets/synth.hpp"
#include "tools/cli_util.hpp"
#include "tools/commands.hpp"

namespace hurdle::tools {

namespace {

struct SynthArgs {
  datasets::SynthOptions synth;
  std::string out;
  std::string noise = "off";
};

int run(SynthArgs& a) {
  datasets::SynthOptions& synth = a.synth;
  synth.out = a.out;
  synth.noise = a.noise == "kinect";
  const auto s = datasets::synthesize(scene_of(synth.scene), synth, progress_bar);
  std::cout << "wrote " << s.frames << " frames of scene '" << s.scene_name << "' (" << s.obstacles
            << " obstacles, " << synth.intrinsics.width << "x" << synth.intrinsics.height
            << ", noise " << a.noise << ", "
            << (s.frames > 0 ? 100.0 * static_cast<double>(s.valid_pixels) /
                                   (static_cast<double>(s.frames) * synth.intrinsics.width *
                                    synth.intrinsics.height)
                             : 0.0)
            << " % valid pixels) to " << a.out
            << ": depth/*.png, depth.txt, groundtruth.txt, camera.json, scene.json\n";
  return 0;
}

}  // namespace

void add_synth_command(CLI::App& app) {
  auto args = std::make_shared<SynthArgs>();
  CLI::App* cmd = app.add_subcommand(
      "synth", "Render a scene along the head-camera path into a TUM-layout dataset");
  cmd->add_option("--scene", args->synth.scene,
                  "Built-in scene (flat, exp1, exp2, course, random:SEED), eval:SEED (hurdle "
                  "eval's scene of "
                  "that seed) or scene JSON file")
      ->required();
  cmd->add_option("--out", args->out, "Dataset folder to write")->required();
  cmd->add_option("--frames", args->synth.frames, "Number of frames")->capture_default_str();
  cmd->add_option("--rate", args->synth.rate_hz, "Frame rate [Hz]")->capture_default_str();
  cmd->add_option("--noise", args->noise, "Sensor model: off (exact) or kinect")
      ->check(CLI::IsMember({"off", "kinect"}))
      ->capture_default_str();
  cmd->add_option("--seed", args->synth.seed, "Seed of the sensor noise")->capture_default_str();
  cmd->callback([args] { run_command([&] { return run(*args); }); });
}

}  // namespace hurdle::tools
