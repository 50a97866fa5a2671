// `hurdle perceive`: detect obstacles and fit SSVs in every frame of a TUM dataset, PCD file or
// folder, or depth image, track them into one environment, and print (or write) both.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "datasets/io.hpp"
#include "perception/obstacle_detector.hpp"
#include "perception/report.hpp"
#include "perception/tracker.hpp"
#include "tools/cli_util.hpp"
#include "tools/commands.hpp"

namespace hurdle::tools {

namespace {

struct PerceiveArgs {
  std::string input, out, ply, overlay, intrinsics;
  std::vector<double> shadows = perception::DetectorOptions::kinect_shadows();
  bool refine_floor = false;
};

int run(const PerceiveArgs& a) {
  const datasets::FrameReader frames(a.input, a.intrinsics);
  perception::DetectorOptions options;
  options.keep_clouds = true;  // the tracker merges views
  options.refine_floor = a.refine_floor;
  options.shadow_baselines.clear();
  for (const double b : a.shadows) {
    if (b != 0.0) options.shadow_baselines.push_back(b);
  }
  perception::ObstacleDetector detector(options);
  perception::TrackerOptions tracker_options;
  tracker_options.fit = options.fit_options();  // one fitting recipe for both
  perception::ObstacleTracker tracker(tracker_options);
  std::vector<perception::FrameObstacles> results;
  int ply_files = 0;
  if (!a.overlay.empty()) std::filesystem::create_directories(a.overlay);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const datasets::Frame frame = frames.read(i);
    perception::FrameObstacles r = detector.detect(frame);
    const auto update = tracker.update(r);
    std::printf("frame %zu  t=%.3f s  floor %s  %zu obstacles  environment +%zu ~%zu -%zu%s%s\n", i,
                r.timestamp, r.floor.found ? "found" : "not found", r.obstacles.size(),
                update.added.size(), update.changed.size(), update.removed.size(),
                r.note.empty() ? "" : "  ", r.note.c_str());
    for (std::size_t k = 0; k < r.obstacles.size(); ++k) {
      const auto& ob = r.obstacles[k];
      std::printf(
          "  %2zu  %-8s %6d pts  height %.3f m  size %.3f x %.3f m  yaw %+.2f  at (%.2f, "
          "%.2f)\n",
          k + 1, ob.kind, ob.points, ob.box.top(), ob.box.size.x(), ob.box.size.y(), ob.box.yaw,
          ob.box.center.x(), ob.box.center.y());
    }
    if (!a.ply.empty()) {
      ply_files += perception::write_ply_files(a.ply, static_cast<int>(i), r);
    }
    if (!a.overlay.empty()) {
      perception::write_overlay_png(
          std::filesystem::path(a.overlay) / ("frame_" + std::to_string(i) + ".png"), frame, r);
    }
    // Kept for the JSON only (without the clouds, which it does not need): without --out the
    // memory stays flat however many frames there are.
    if (!a.out.empty()) {
      for (auto& ob : r.obstacles) {
        std::vector<Eigen::Vector3d>().swap(ob.cloud);
        std::vector<Eigen::Vector3d>().swap(ob.strip);
        std::vector<Eigen::Vector3d>().swap(ob.unseen);
      }
      results.push_back(std::move(r));
    }
  }
  const auto environment = tracker.environment();
  std::printf("environment: %zu tracked obstacles\n", environment.size());
  for (const auto& t : environment) {
    std::printf(
        "  id %-3llu %6d pts  seen %3d frames  height %.3f m  size %.3f x %.3f m  at (%.2f, "
        "%.2f)  v %.2f m/s\n",
        static_cast<unsigned long long>(t.id), t.points, t.hits, t.box.top(), t.box.size.x(),
        t.box.size.y(), t.box.center.x(), t.box.center.y(), t.velocity.norm());
  }
  if (!a.out.empty()) {
    std::ofstream out(a.out);
    out << perception::to_json(results, &environment) << "\n";
    if (!out) throw std::runtime_error("cannot write '" + a.out + "'");
    std::printf("wrote %s\n", a.out.c_str());
  }
  if (ply_files > 0) std::printf("wrote %d PLY files to %s\n", ply_files, a.ply.c_str());
  return 0;
}

}  // namespace

void add_perceive_command(CLI::App& app) {
  auto args = std::make_shared<PerceiveArgs>();
  CLI::App* cmd = app.add_subcommand(
      "perceive",
      "Detect obstacles and fit SSVs in a TUM dataset, PCD file or folder, or depth image");
  cmd->add_option("INPUT", args->input,
                  "TUM-layout folder, .pcd file or folder, or 16-bit depth .png/.tiff")
      ->required();
  cmd->add_option("--out", args->out, "Write the results as JSON");
  cmd->add_option("--ply", args->ply, "Write clusters and SSV meshes as PLY into this folder");
  cmd->add_option("--overlay", args->overlay,
                  "Write a PNG per frame (depth, clusters, unseen points, SSVs, boxes) "
                  "into this folder");
  cmd->add_option("--shadow-baselines", args->shadows,
                  "Offsets [m] along the camera's x of the viewpoints a depth pixel needs besides "
                  "the camera (the projector; for registered depth also the depth camera), "
                  "comma-separated; 0: no shadow test")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--intrinsics", args->intrinsics,
                  "PCL grabber intrinsics XML (for a depth image)");
  cmd->add_flag("--refine-floor", args->refine_floor,
                "Refine the floor plane to its least-squares fixed point (sub-millimetre on "
                "Kinect-like noise, faster; off: RANSAC's own refinement, as in the closed loop)");
  cmd->callback([args] { run_command([&] { return run(*args); }); });
}

}  // namespace hurdle::tools
