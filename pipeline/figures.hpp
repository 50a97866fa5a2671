#pragma once

/// @file
/// The seed paper's figures for a walk, as PNG files drawn with PLplot (cairo): Fig. 3, the top
/// view of the step sequence (stance feet, the obstacles' boxes, the feet's TCP paths, ideal
/// dashed), and Fig. 4, the vertical (z_F) and lateral (y_F) motion of both feet over time
/// (ideal w0 dashed, the tracked reference with RCA's modification solid).

#include <string>

#include "walking/walk.hpp"

namespace hurdle::pipeline {

/// Writes fig3.png and fig4.png into `dir` (which must exist). Throws std::runtime_error naming
/// the file when it cannot be written, std::invalid_argument for an empty walk.
void write_walk_figures(const walking::WalkLog& log, const std::string& dir);

}  // namespace hurdle::pipeline
