#pragma once

/// @file
/// Perception results as JSON (the `hurdle perceive --out` format), as PLY files and as
/// pictures (OpenCV inside the .cpp).

#include <filesystem>
#include <string>
#include <vector>

#include "perception/obstacle_detector.hpp"
#include "perception/tracker.hpp"

namespace hurdle::perception {

/// {"frame": "world"|"floor"|"camera", "frames": [{"timestamp", "obstacles": [{"id", "points",
/// "kind", "ssvs": [{"type", "vertices", "radius"}], "box": {"center", "size", "yaw"}}]}],
/// "floor": {"normal", "offset"}, "environment": [...]}, metres. Frame obstacles are numbered
/// per frame; "environment" holds the tracked obstacles at the end with their stable ids (and
/// "velocity", "hits"), or the last frame's obstacles if `environment` is null.
std::string to_json(const std::vector<FrameObstacles>& frames,
                    const std::vector<TrackedObstacle>* environment = nullptr);

/// Writes, for each obstacle k of a frame, DIR/frame_F_obstacle_K_points.ply (the cluster,
/// needs DetectorOptions::keep_clouds), DIR/frame_F_obstacle_K_unseen.ply (its unseen points,
/// where it has any, also with keep_clouds) and DIR/frame_F_obstacle_K_ssv.ply (its SSVs
/// tessellated within 2 mm). Returns the number of files written. Throws std::runtime_error.
int write_ply_files(const std::filesystem::path& dir, int frame_index, const FrameObstacles& frame);

/// Writes a picture of one frame's results as PNG: the depth image in grey (near is bright,
/// no depth black), each obstacle's cluster points in its own colour, its unseen points in a
/// paler one, its SSVs' tessellated wireframe in that colour, its box in white and a label.
/// `results` must come from detecting `frame` (its X_WC projects W into the image); clouds
/// appear only with DetectorOptions::keep_clouds. Throws std::invalid_argument if the image
/// and intrinsics disagree, std::runtime_error if the file cannot be written.
void write_overlay_png(const std::filesystem::path& path, const datasets::Frame& frame,
                       const FrameObstacles& results);

}  // namespace hurdle::perception
