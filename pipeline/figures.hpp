#pragma once

/// @file
/// The paper's figures for a walk, as PNG files drawn with PLplot (cairo): Fig. 3, the top
/// view of the step sequence (stance feet, the obstacles' boxes, the feet's TCP paths, ideal
/// dashed), and Fig. 4, the vertical (z_F) and lateral (y_F) motion of both feet over time
/// (ideal w0 dashed, the tracked reference with RCA's modification solid).

#include <string>
#include <vector>

#include "walking/walk.hpp"

namespace hurdle::pipeline {

struct GroundTruthReport;

/// Writes fig3.png and fig4.png into `dir` (which must exist). Throws std::runtime_error naming
/// the file when it cannot be written, std::invalid_argument for an empty walk.
void write_walk_figures(const walking::WalkLog& log, const std::string& dir);

/// Writes clearance.png into `dir` (which must exist): over time, the true clearance between the
/// robot's solids and the scene's meshes (`truth`, check_ground_truth of `log`), the collision
/// model's SSV clearance to the obstacle SSVs, and the floor clearance of the swing solids [cm],
/// with the least true clearance marked. Throws like write_walk_figures(), and
/// std::invalid_argument when `truth` is not of `log` (another cycle count).
void write_clearance_figure(const walking::WalkLog& log, const GroundTruthReport& truth,
                            const std::string& dir);

/// One scene of an evaluation in the outcome plot.
struct OutcomePoint {
  double height_m = 0.0;  ///< the tallest obstacle's height
  double width_m = 0.0;   ///< the widest obstacle's extent across the walk
  int outcome = 0;        ///< Outcome (evaluation.hpp) as an int: crossed, stopped, collided, failed
  int label = 0;  ///< Label (evaluation.hpp) as an int: passable, marginal, impassable
};

/// Writes a scatter plot of scenes' outcomes (colour) and labels (circle: passable, square:
/// marginal, cross: impassable) against obstacle height and width to `path` (PNG). Throws like
/// write_walk_figures().
void write_outcome_plot(const std::vector<OutcomePoint>& points, const std::string& path,
                        const std::string& title);

}  // namespace hurdle::pipeline
