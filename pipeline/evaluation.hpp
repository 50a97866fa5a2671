#pragma once

/// @file
/// The random-suite evaluation behind `hurdle eval`: seeded scenes of one to three obstacles of
/// every shape, each labelled passable or not from its true geometry before it is walked, then
/// walked with SSTA and RCA among the obstacles' SSV models and judged by the outcome.

#include <functional>
#include <string>
#include <vector>

#include "datasets/scene.hpp"
#include "pipeline/closed_loop.hpp"
#include "pipeline/obstacle_models.hpp"
#include "walking/collision_model.hpp"
#include "walking/robot_model.hpp"
#include "walking/walk.hpp"

namespace hurdle::pipeline {

/// The seeded scene of the evaluation suite: one to three obstacles (box, prism, cylinder,
/// sphere or an irregular closed mesh, a "rock") 1.0-3.2 m ahead, from low bumps to walls,
/// beside, across or off the walking path. Same seed, same scene.
datasets::Scene evaluation_scene(unsigned seed);

/// The passable rule, applied to the true geometry before a scene is walked: SSTA's decisions
/// (walking/ssta.hpp, with `options`' limits) on each obstacle's true shape, i.e. the
/// axis-aligned box of its true surface in W, which is all SSTA reads of an obstacle (its
/// footprint's rectangle and its top). Impassable: SSTA would stop before an obstacle (`reason`
/// names it and the limit). Marginal: passable, but not once every true box is grown by `margin`
/// [m] on each side and on top: within the SSV models' inflation of a limit, where the models
/// (not the robot) decide. Passable otherwise.
enum class Label { kPassable, kMarginal, kImpassable };
/// "passable", "marginal", "impassable".
const char* to_string(Label l);
struct PassableLabel {
  Label label = Label::kPassable;
  std::string reason;
};
PassableLabel label_passable(const datasets::Scene& scene, double distance, double step_length,
                             const walking::StepLimits& limits, const walking::SstaOptions& options,
                             double margin);

enum class Outcome {
  kCrossed,        ///< reached the goal without contact
  kStoppedSafely,  ///< SSTA stopped the robot before an obstacle, reason given, no contact
  kCollided,       ///< a cycle in contact with an obstacle
  kFailed,         ///< the controller stopped (e.g. a reference out of reach), no contact
};
/// "crossed", "stopped_safely", "collided", "failed".
const char* to_string(Outcome o);

struct EvalOptions {
  int count = 100;    ///< scenes in the suite
  unsigned seed = 1;  ///< scene k of the suite has seed `seed + k`
  int jobs = 0;       ///< parallel walks (TBB); 0: one per hardware thread
  int shard = 0;      ///< run only the scenes k with k % shards == shard
  int shards = 1;
  double step_length = 0.3;  ///< of the approach steps [m]
  /// The passable rule's margin [m] (label_passable): the enclosing models' inflation of the
  /// true shapes' boxes is at most 1.5 cm per side (3 cm slabs), a mesh's more.
  double label_margin = 0.02;
  walking::Avoidance avoidance = walking::Avoidance::kBoth;
  ObstacleModelKind models = ObstacleModelKind::kEnclosing;
  /// true: each scene is walked with perception in the loop (run_closed_loop with
  /// `closed_loop`; its avoidance and step length are the ones above) instead of among the
  /// models of the true obstacles; the label and the ground truth stay the true geometry's.
  bool perception = false;
  /// The closed loop's options (default: the head camera at 320x240 and 15 Hz, Kinect noise,
  /// the scene's seed for the sensor model).
  ClosedLoopOptions closed_loop = default_closed_loop();
  static ClosedLoopOptions default_closed_loop();
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// One scene's row of the summary.
struct SceneResult {
  unsigned seed = 0;
  int obstacles = 0;
  std::string shapes;         ///< e.g. "box,cylinder"
  double max_height_m = 0.0;  ///< the tallest obstacle's true height
  double max_width_m = 0.0;   ///< the widest true extent across the walk (y) of any obstacle
  Label label = Label::kPassable;
  std::string label_reason;  ///< why not passable
  Outcome outcome = Outcome::kCrossed;
  std::string reason;  ///< SSTA's stop reason, the controller's, or the contact
  double min_clearance_m = 0.0;
  std::string clearance_source;  ///< what min_clearance_m measures
  int contact_cycles = 0;
  int collisions = 0;  ///< contact events (runs of contact cycles)
  int steps = 0;
  long long failing_obstacle = -1;  ///< the obstacle stopped at or hit, else -1
  double walk_time_s = 0.0;         ///< wall time of the scene
  /// With perception: frames perceived, and whether SSTA decided on each true obstacle as it
  /// would have on the true geometry.
  int frames = 0;
  bool decisions_match = true;
};

struct EvalSummary {
  int scenes = 0;
  int passable = 0;
  int marginal = 0;
  int impassable = 0;
  int crossed = 0;
  int stopped_safely = 0;
  int collided = 0;
  int failed = 0;
  int passable_crossed = 0;       ///< passable scenes crossed
  int impassable_stopped = 0;     ///< impassable scenes stopped safely
  int marginal_crossed = 0;       ///< marginal scenes crossed
  int decisions_differ = 0;       ///< scenes where perception changed an SSTA decision
  std::vector<SceneResult> rows;  ///< by seed
  /// Recounts the totals from `rows`.
  void recount();
};

/// Labels and walks one scene (seed for the row), the obstacles modelled by `options.models`,
/// the walk a metre past the farthest obstacle. The clearance and contacts are the ground
/// truth's (check_ground_truth: the true link solids against the true meshes and the floor).
/// Never throws for a scene the walker rejects: that is a kFailed row with the reason.
SceneResult evaluate_scene(const datasets::Scene& scene, unsigned seed,
                           const walking::RobotModel& model,
                           const walking::CollisionModel& collision, const EvalOptions& options);

/// The suite (or its shard), scenes walked in parallel with TBB. `progress(done, total)` is
/// called after each scene from one thread at a time.
EvalSummary run_evaluation(const walking::RobotModel& model,
                           const walking::CollisionModel& collision, const EvalOptions& options,
                           const std::function<void(int, int)>& progress = {});

/// The summary as JSON: the totals and a row per scene.
std::string to_json(const EvalSummary& summary);
/// Parses to_json()'s output; `source` names the file in errors. Throws std::invalid_argument
/// naming the source and the field that is missing or malformed.
EvalSummary summary_from_json(const std::string& text, const std::string& source);
/// Joins summaries (e.g. of shards): rows by seed, a seed in two summaries once. Throws
/// std::invalid_argument if one seed has different outcomes in two summaries.
EvalSummary merge(const std::vector<EvalSummary>& summaries);

/// Writes summary.json and summary.png (the outcomes against the tallest obstacle's height and
/// the widest's width) into `dir` (created if missing).
void write_summary(const EvalSummary& summary, const std::string& dir);

}  // namespace hurdle::pipeline
