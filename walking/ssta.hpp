#pragma once

/// @file
/// Step sequence and heuristic trajectory adaption (SSTA, the paper, section III-B): once per
/// step, from each obstacle's bounding box (its SSVs' extent along and across the walk and their
/// top), decide whether one foot steps beside it, both feet overcome it (stance feet a safety
/// margin in front of and behind it; each swing foot over it or around it, by the box's aspect
/// ratio) or it is too large, in which case the robot stops before it. Then place the footsteps
/// and shift the swing feet's supporting points: raised to the box's height for a foot going
/// over, shifted sideways by the overlap for a foot going around. The result only approximately
/// avoids the obstacles; RCA does the rest.
///
/// Straight walks along +x of W from feet side by side at x = start_x (the paper's experiments).

#include <array>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "geometry/bounding_box.hpp"
#include "geometry/collision_environment.hpp"
#include "geometry/ssv.hpp"
#include "walking/footstep.hpp"
#include "walking/step_planner.hpp"
#include "walking/swing_trajectory.hpp"

namespace hurdle::walking {

/// An obstacle as walking sees it: an id and SSVs in W (the collision environment's input).
struct Obstacle {
  geometry::ObstacleId id = 0;
  std::vector<geometry::Ssv> ssvs_W;
};

struct SstaOptions {
  double safety_margin = 0.03;    ///< between a stance sole and an obstacle's box, in x [m]
  double lateral_margin = 0.03;   ///< between a swing foot going around and the box, in y [m]
  double over_clearance = 0.03;   ///< swing sole above the box's top when going over [m]
  double max_over_height = 0.26;  ///< highest box top a swing foot goes over [m]
  /// On the longest steps the swing foot, near the end of the leg's reach, no longer keeps its
  /// clearance over the tallest boxes: the highest box top falls linearly from max_over_height
  /// on steps of long_over_step to max_over_height_longest on steps of max_overcome_step [m].
  /// Measured with `hurdle walk --scene eval:S` over the boxes of the 1000-scene suite: 0.52 m
  /// steps over tops of 0.259 m left the swing sole 2.4-2.7 cm inside the obstacle's model (one
  /// touched the true box); tops up to 0.246 m left it 1.6-2.0 cm inside; 0.483 m steps over
  /// 0.253 m, 2.4 cm. On an untuned suite (seed 3001) a 0.52 m step over a prism's model top of
  /// 0.248 m left the sole 1.65 cm inside the model, and its heel touched the true prism's far
  /// edge (a prism's enclosing model lies closer to its faces than a box's): 0.24 m.
  double long_over_step = 0.48;
  double max_over_height_longest = 0.24;
  double max_around_shift = 0.15;  ///< largest sideways shift of a swing foot going around [m]
  /// A foot goes around rather than over when its overlap with the box (the shift less the
  /// lateral margin) is at most this [m], whatever the box's aspect ratio (a small sideways
  /// shift is cheaper than lifting the foot).
  double around_preferred_shift = 0.05;
  double max_beside_shift = 0.12;     ///< largest lateral shift of the footholds of one foot [m]
  double max_overcome_step = 0.52;    ///< longest step from in front of a box to behind it [m]
  double overcome_step_time = 1.4;    ///< the steps over or around a box [s]
  double over_pitch = 0.20;           ///< toes-down pitch while rising over a box [rad]
  /// Legs straddling a tall box in double support lean over it: the stance feet stand farther
  /// from it by shank_lean x (box top - lean_height) [-, m].
  double shank_lean = 0.35, lean_height = 0.20;
  /// A stance leg in front of an obstacle that the other foot passes (around it, the legs
  /// straddling it, or over it beside a foot going around) leans farther where the obstacle
  /// stands in its own sole's lane: the body moves onto the other foot, landing behind the
  /// obstacle, and the shank tilts over it. Such a stance foot stands back by
  /// shank_lean x (the obstacle's highest point over its sole's lane - lane_lean_height),
  /// where that exceeds the lean over the top. Measured with `hurdle walk --scene eval:S` on
  /// untuned 1000-scene suites (seeds 2646, 2709, 2151): as the body moved onto the lead foot
  /// 0.43-0.48 m ahead, the trailing shank's front reached 4.5 cm past the toe at 0.23 m and
  /// 9.8 cm past it at 0.385 m, into the true obstacle. At most lean_height [m].
  double lane_lean_height = 0.10;
  /// The longest step past a straddled box, from in front of it to behind it, the feet wide
  /// apart [m]. Measured on the 1000-scene suite (seed 1): straddle steps of 0.495-0.52 m with
  /// the feet 0.25-0.28 m apart took the pelvis or hip adduction to its hardware limit (seeds
  /// 232, 233, 442, 606, 711, 725; the robot stopped without contact); exp2's prism, straddled
  /// with a 0.484 m step, is passed with 5.3 cm.
  double max_straddle_step = 0.49;
  /// Feet that both swing around a box between them stand this much wider in front of and behind
  /// it (at most their shift), so that the legs straddle it [m].
  double straddle_widening = 0.05;
  /// A foot going over lands this much farther behind the box (room to come down), within
  /// max_overcome_step [m].
  double over_landing_margin = 0.05;
  /// An obstacle between the feet paths that is too deep to overcome in one step (a perceived
  /// model reaching far behind what the camera saw) and at most this high is passed in several
  /// steps, both feet around it: their footholds beside it shifted outward, the legs straddling
  /// it (within StepLimits::max_step_width) [m]. 0 (the default): never, such an obstacle is
  /// too large. The closed loop sets 0.40: on exp2 with perception in the loop (the prism's
  /// model 0.34 m deep and 0.345 m high, the space behind it unseen) the feet pass it in two
  /// steps 0.356 m apart without contact (4.3 cm true clearance).
  double max_straddle_height = 0.0;
  /// [m] In front of an obstacle too large to pass whose top reaches stop_margin_height [m] (the
  /// knees: about 0.47 m in the nominal posture) the robot stops this much farther back than the
  /// safety margin and its legs' lean. 0 (the default): no farther. The closed loop sets 0.03:
  /// there the robot marks time while the camera sees more, each lifted foot bringing its knee
  /// forward, and at the margin and lean in front of 0.5 m models RCA pushed a lifted foot back
  /// off the model until the ankle's flexion reached its hardware limit (perception suite seeds
  /// 54 and 65).
  double stop_margin = 0.0, stop_margin_height = 0.45;
  void validate() const;              ///< throws std::invalid_argument naming the field
  /// The highest box top a swing foot goes over on a step of `step` [m].
  double over_height_limit(double step) const;
};

enum class ObstacleDecision { kNotInPath, kStepBeside, kOvercome, kTooLarge };
enum class SwingMode { kNone, kOver, kAround };
const char* to_string(ObstacleDecision d);
const char* to_string(SwingMode m);

/// SSTA's decision for one obstacle (or one group of obstacles too close to stand between).
struct ObstaclePlan {
  std::vector<geometry::ObstacleId> ids;  ///< the obstacles of the group (one, usually)
  geometry::GravityAlignedBox box;         ///< of the group's SSVs
  ObstacleDecision decision = ObstacleDecision::kNotInPath;
  std::array<SwingMode, 2> swing{SwingMode::kNone, SwingMode::kNone};  ///< per foot (Side)
  std::array<double, 2> shift{0.0, 0.0};  ///< lateral shift of each foot [m] (+ = left)
  double over_height = 0.0;               ///< swing sole height over the box [m]
  std::string reason;                     ///< why too large (empty otherwise)
  /// kOvercome: the steps each foot takes past it: 1, or more when both feet go around an
  /// obstacle too deep for one step (SstaOptions::max_straddle_height).
  int passage_steps = 1;
  /// kTooLarge because it lies within the safety margin of the feet the plan starts from (a
  /// re-plan while the feet are at or over it).
  bool at_start = false;
};

/// How SSTA changes one footstep's swing.
struct SwingEdit {
  SwingMode mode = SwingMode::kNone;
  double height = 0.0;  ///< kOver: sole height across the box [m]
  double shift = 0.0;   ///< kAround: lateral shift of the interior supporting points [m]
  double x_begin = 0.0, x_end = 0.0;  ///< the box's x range in W [m]
  double pitch = 0.0;                 ///< kOver: toes-down pitch while rising [rad]
  int obstacle = -1;                  ///< index into SstaPlan::obstacles
};

struct SstaPlan {
  std::vector<Footstep> footsteps;
  std::vector<SwingEdit> edits;  ///< one per footstep
  std::vector<ObstaclePlan> obstacles;
  bool stops_early = false;  ///< an obstacle is too large: the footsteps end before it
  std::string stop_reason;
  /// [m] with stops_early: how far the feet already stand past where the plan stops them in
  /// front of that obstacle (inside its safety margin and lean: a model that grew or came
  /// nearer; SSTA plans no step back): the starting feet's, or where the plan lands behind an
  /// obstacle passed before it; 0 if they stand behind the stop.
  double stop_overrun = 0.0;
  double planning_time_ms = 0.0;
};

/// Plans a straight walk of `distance` [m] along +x from feet side by side at x = start_x (sole
/// centres at y = +-nominal_step_width / 2) with steps of at most `step_length`, around and over
/// `obstacles`. Throws std::invalid_argument on bad arguments (NaN, negative distance).
SstaPlan plan_ssta(double start_x, double distance, double step_length,
                   std::span<const Obstacle> obstacles, const StepLimits& limits,
                   const SstaOptions& options = {});

/// Where a plan starts: the soles standing side by side or staggered (as committed footsteps
/// left them, e.g. when OnlineWalk re-plans the future) and the foot that swings next.
struct SstaStart {
  std::array<FootPose, 2> feet;  ///< index Side, in W
  Side next = Side::kRight;
  /// [m] an obstacle may come this much inside the safety margin of the lead foot before it is
  /// too large to start from (a re-plan from committed feet placed for a model that has since
  /// grown a little); 0 for a fresh start.
  double margin_slack = 0.0;
};

/// The same plan from `start` to feet side by side at x = goal_x [m]: the walk continues from the
/// lead foot (staggered feet: the trailing foot, which swings next, steps past it), and an
/// obstacle within the safety margin of the lead foot (or between the feet) is too large; one
/// whose centre lies behind the trailing foot's and that ends before its toe is passed.
/// With feet side by side at x = s and the right foot next this is plan_ssta(s, goal_x - s, ...).
/// Throws std::invalid_argument on bad arguments or when a footstep leaves the limits.
SstaPlan plan_ssta(const SstaStart& start, double goal_x, double step_length,
                   std::span<const Obstacle> obstacles, const StepLimits& limits,
                   const SstaOptions& options = {});

/// The footstep's default supporting points changed by `edit` (unchanged for kNone). The ends
/// stay; z never goes below the lower end.
SwingSupportPoints adapt_swing(const SwingSupportPoints& points, const SwingEdit& edit,
                               double foot_length);

}  // namespace hurdle::walking
