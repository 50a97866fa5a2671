#pragma once

/// @file
/// The exact ground-truth clearance of a whole walk: every cycle, the robot's true link geometry
/// (walking::TrueSolid boxes and cylinders, posed by the achieved joint motion) against the
/// scene's true obstacle meshes (moving ones where they are at the cycle's time) and the floor.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "datasets/ground_truth.hpp"
#include "datasets/scene.hpp"
#include "geometry/convex_distance.hpp"
#include "walking/collision_model.hpp"
#include "walking/kinematics.hpp"
#include "walking/robot_model.hpp"
#include "walking/walk.hpp"

namespace hurdle::pipeline {

struct GroundTruthOptions {
  /// A solid that is not part of a stance foot touches the floor when its lowest point is more
  /// than this [m] below z = 0. The achieved motion carries the controller's task error, so a
  /// swing sole at lift-off and touch-down reaches z = 0 only up to it (on exp1 with SSTA and RCA
  /// the least height of a swing solid was -0.28 mm, the left toes at t = 9.66 s): 1 mm keeps that
  /// out of the contacts while a toe or heel scraping the floor still counts.
  double floor_tolerance = 1e-3;
  /// Beyond this distance [m] the clearance is only bounded (datasets::TrueClearance).
  double max_distance = 1.0;
  /// The bodies of the two feet (index walking::Side): their solids and those of their
  /// descendants (the toes) are a stance foot's, not in floor contact, while the foot stands.
  std::array<std::string, 2> foot_bodies{"left_foot", "right_foot"};
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// Where and when a clearance was least.
struct GroundTruthWhere {
  double distance = 1e9;  ///< [m]; 0 when intersecting an obstacle, negative below the floor
  double t = 0.0;         ///< the cycle's time [s]
  std::string link;       ///< the robot body (walking::CollisionSegment::body_name)
  int obstacle_id = -1;   ///< the scene obstacle's id; -1 for the floor or none
  std::string obstacle;   ///< the id as text, or "floor"; empty if none
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  ///< witness point on the robot's solid
};

/// A run of consecutive contact cycles.
struct ContactEvent {
  double t_begin = 0.0, t_end = 0.0;  ///< first and last contact cycle [s]
  int cycles = 0;
  GroundTruthWhere deepest;  ///< the event's least distance (the first cycle that reached it)
};

struct GroundTruthReport {
  /// Least true robot-obstacle distance over the walk [m] (0 in contact), and where.
  double min_clearance_m = 1e9;
  GroundTruthWhere closest;
  /// Least height above the floor of any solid not of a stance foot [m], and where.
  double min_floor_clearance_m = 1e9;
  GroundTruthWhere closest_floor;
  /// Cycles with a robot solid touching an obstacle or (beyond floor_tolerance) the floor.
  int contact_cycles = 0;
  int collisions = 0;  ///< contact events: runs of contact cycles
  std::vector<ContactEvent> events;
  /// Per cycle (WalkLog::samples order): time, least robot-obstacle distance (max_distance where
  /// nothing is nearer: then a lower bound) and least floor clearance of the non-stance solids [m].
  std::vector<double> t;
  std::vector<double> clearance_m;
  std::vector<double> floor_clearance_m;
};

/// The true solids of every segment of `collision` at `state`, in W, appended in segment order
/// (and each segment's solids in file order) to `solids_W`; `segment_of` (if given) receives each
/// solid's segment index. `kin` is a workspace for `robot`.
void robot_solids(const walking::RobotModel& robot, const walking::CollisionModel& collision,
                  const walking::RobotState& state, walking::KinematicsData& kin,
                  std::vector<geometry::ConvexSolid>& solids_W, std::vector<int>* segment_of);

/// Checks every cycle of `log` (its states, at the samples' times) against `scene`'s true
/// obstacles and the floor. Which foot stands comes from the log: in double support both, in
/// single support the foot that is not log.footsteps[sample.step].swing. Throws
/// std::invalid_argument when the log is inconsistent (states and samples of different counts, a
/// single-support sample without its footstep), the model lacks a foot body, or on bad options.
GroundTruthReport check_ground_truth(const datasets::Scene& scene, const walking::RobotModel& robot,
                                     const walking::CollisionModel& collision,
                                     const walking::WalkLog& log,
                                     const GroundTruthOptions& options = {});

/// Puts the ground truth into the walk's report: min_clearance_m, contact_cycles, collisions and
/// closest_* become the true geometry's (the SSV figures stay in ssv_min_clearance_m and
/// ssv_contact_cycles), min_floor_clearance_m is set and min_clearance_source names the check.
void use_ground_truth(const GroundTruthReport& truth, walking::WalkReport& report);

}  // namespace hurdle::pipeline
