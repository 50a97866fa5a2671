#pragma once

/// @file
/// The SSV models of a scene's obstacles, as the walking module meets them: for the paper's two
/// experiments the paper's own hand models, otherwise SSVs that enclose the true shape.

#include <vector>

#include "datasets/scene.hpp"
#include "walking/ssta.hpp"

namespace hurdle::pipeline {

/// How obstacles become SSVs.
enum class ObstacleModelKind {
  /// The paper's models where an obstacle is one of its experiments' (exp1's box: one line-SSV of
  /// radius 10 cm along the box, axis 7 cm above the floor; exp2's prism: one triangle-SSV over
  /// its mid cross-section, radius half its depth), else enclosing ones.
  kPaper,
  /// SSVs that enclose the true shape exactly: a box cut across its thinnest extent into
  /// slabs at most 3 cm thick (at most six), each by two triangle-SSVs over its mid-plane
  /// (radius half the slab); a prism likewise cut along its depth, each layer by the
  /// triangle-SSV of its mid cross-section; a cylinder by a line-SSV along its axis; a sphere
  /// by a point-SSV; a mesh by perception's least-volume fit of its vertices or the layered
  /// SSVs of their gravity-aligned or W-aligned box, whichever is shortest over the floor.
  kEnclosing,
};

/// Every obstacle of `scene` at time t [s] (moving obstacles where they are then), in W.
std::vector<walking::Obstacle> obstacle_models(const datasets::Scene& scene, double t = 0.0,
                                               ObstacleModelKind kind = ObstacleModelKind::kPaper);

/// One obstacle's model (see obstacle_models()).
walking::Obstacle obstacle_model(const datasets::SceneObstacle& obstacle, double t,
                                 ObstacleModelKind kind);

}  // namespace hurdle::pipeline
