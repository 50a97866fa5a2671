#include "pipeline/ground_truth.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace hurdle::pipeline {

void GroundTruthOptions::validate() const {
  if (!std::isfinite(floor_tolerance) || floor_tolerance < 0.0) {
    throw std::invalid_argument(
        "GroundTruthOptions: expected floor_tolerance finite and >= 0 [m], got " +
        std::to_string(floor_tolerance));
  }
  if (!std::isfinite(max_distance) || !(max_distance > 0.0)) {
    throw std::invalid_argument(
        "GroundTruthOptions: expected max_distance finite and > 0 [m], got " +
        std::to_string(max_distance));
  }
}

void robot_solids(const walking::RobotModel& robot, const walking::CollisionModel& collision,
                  const walking::RobotState& state, walking::KinematicsData& kin,
                  std::vector<geometry::ConvexSolid>& solids_W, std::vector<int>* segment_of) {
  walking::forward_kinematics(robot, state, kin);
  for (std::size_t i = 0; i < collision.segments.size(); ++i) {
    const walking::CollisionSegment& seg = collision.segments[i];
    const Eigen::Isometry3d& X_WB = kin.X_WB.at(static_cast<std::size_t>(seg.body));
    for (const walking::TrueSolid& s : seg.solids_B) {
      const Eigen::Isometry3d X_WS = X_WB * s.X_BS;
      solids_W.push_back(s.kind == walking::TrueSolid::Kind::kBox
                             ? geometry::ConvexSolid::box(X_WS, s.size)
                             : geometry::ConvexSolid::cylinder(X_WS, s.size.x(), s.size.z()));
      if (segment_of) segment_of->push_back(static_cast<int>(i));
    }
  }
}

GroundTruthReport check_ground_truth(const datasets::Scene& scene, const walking::RobotModel& robot,
                                     const walking::CollisionModel& collision,
                                     const walking::WalkLog& log,
                                     const GroundTruthOptions& options) {
  options.validate();
  if (log.states.size() != log.samples.size()) {
    throw std::invalid_argument("check_ground_truth: expected one state per sample, got " +
                                std::to_string(log.states.size()) + " states for " +
                                std::to_string(log.samples.size()) + " samples");
  }
  // Per segment: the foot (0 left, 1 right) it belongs to, or -1.
  std::array<int, 2> foot_body{};
  for (int f = 0; f < 2; ++f) {
    try {
      foot_body[static_cast<std::size_t>(f)] =
          robot.body_index(options.foot_bodies[static_cast<std::size_t>(f)]);
    } catch (const std::out_of_range&) {
      throw std::invalid_argument("check_ground_truth: expected a foot body '" +
                                  options.foot_bodies[static_cast<std::size_t>(f)] +
                                  "' in the robot model '" + robot.name() + "', found none");
    }
  }
  std::vector<int> segment_foot(collision.segments.size(), -1);
  for (std::size_t i = 0; i < collision.segments.size(); ++i) {
    for (int f = 0; f < 2; ++f) {
      if (robot.is_ancestor(foot_body[static_cast<std::size_t>(f)], collision.segments[i].body)) {
        segment_foot[i] = f;
      }
    }
  }

  datasets::TrueClearance::Options gt_options;
  gt_options.max_distance = options.max_distance;
  const datasets::TrueClearance gt(scene, gt_options);
  walking::KinematicsData kin(robot);
  std::vector<geometry::ConvexSolid> solids;
  std::vector<int> segment_of;
  std::vector<datasets::SolidClearance> clearance;

  GroundTruthReport rep;
  const std::size_t n = log.samples.size();
  rep.t.reserve(n);
  rep.clearance_m.reserve(n);
  rep.floor_clearance_m.reserve(n);
  bool in_contact = false;
  for (std::size_t k = 0; k < n; ++k) {
    const walking::WalkSample& w = log.samples[k];
    // The standing feet of this cycle.
    std::array<bool, 2> stance{true, true};
    if (!w.double_support) {
      if (w.step < 0 || static_cast<std::size_t>(w.step) >= log.footsteps.size()) {
        throw std::invalid_argument(
            "check_ground_truth: single-support sample at t = " + std::to_string(w.t) +
            " s names footstep " + std::to_string(w.step) + ", expected one of the log's " +
            std::to_string(log.footsteps.size()));
      }
      stance[static_cast<std::size_t>(
          walking::index(log.footsteps[static_cast<std::size_t>(w.step)].swing))] = false;
    }
    solids.clear();
    segment_of.clear();
    robot_solids(robot, collision, log.states[k], kin, solids, &segment_of);
    // Only the cycle's least distance is needed (a contact makes it 0): query_least.
    const int least = gt.query_least(solids, w.t, clearance);

    GroundTruthWhere cycle_obstacle, cycle_floor;
    bool contact = false;
    if (least >= 0) {
      const datasets::SolidClearance& c = clearance[static_cast<std::size_t>(least)];
      cycle_obstacle = {
          c.distance,
          w.t,
          collision.segments[static_cast<std::size_t>(segment_of[static_cast<std::size_t>(least)])]
              .body_name,
          c.obstacle_id,
          std::to_string(c.obstacle_id),
          c.p_solid_W};
      contact = c.intersecting;
    } else {
      cycle_obstacle.distance = options.max_distance;  // nothing nearer: a lower bound
    }
    for (std::size_t i = 0; i < solids.size(); ++i) {
      const datasets::SolidClearance& c = clearance[i];
      const auto seg = static_cast<std::size_t>(segment_of[i]);
      const int foot = segment_foot[seg];
      if (foot >= 0 && stance[static_cast<std::size_t>(foot)]) continue;
      if (c.floor_distance < cycle_floor.distance) {
        cycle_floor = {c.floor_distance, w.t,        collision.segments[seg].body_name, -1,
                       "floor",          c.p_floor_W};
      }
      contact = contact || c.floor_distance < -options.floor_tolerance;
    }
    rep.t.push_back(w.t);
    rep.clearance_m.push_back(cycle_obstacle.distance);
    rep.floor_clearance_m.push_back(cycle_floor.distance);
    if (cycle_obstacle.distance < rep.min_clearance_m) {
      rep.min_clearance_m = cycle_obstacle.distance;
      rep.closest = cycle_obstacle;
    }
    if (cycle_floor.distance < rep.min_floor_clearance_m) {
      rep.min_floor_clearance_m = cycle_floor.distance;
      rep.closest_floor = cycle_floor;
    }
    if (contact) {
      ++rep.contact_cycles;
      // The cycle's deepest contact: an obstacle contact (distance 0) before a floor one within
      // the tolerance; the floor when it is the lower.
      const GroundTruthWhere& deepest = cycle_floor.distance < -options.floor_tolerance &&
                                                cycle_floor.distance < cycle_obstacle.distance
                                            ? cycle_floor
                                            : cycle_obstacle;
      if (!in_contact) {
        ++rep.collisions;
        rep.events.push_back({w.t, w.t, 0, deepest});
      }
      ContactEvent& e = rep.events.back();
      e.t_end = w.t;
      ++e.cycles;
      if (deepest.distance < e.deepest.distance) e.deepest = deepest;
    }
    in_contact = contact;
  }
  return rep;
}

void use_ground_truth(const GroundTruthReport& truth, walking::WalkReport& report) {
  report.min_clearance_m = truth.min_clearance_m;
  report.contact_cycles = truth.contact_cycles;
  report.collisions = truth.collisions;
  report.min_floor_clearance_m = truth.min_floor_clearance_m;
  report.closest_t = truth.closest.t;
  report.closest_link = truth.closest.link;
  report.closest_obstacle =
      truth.closest.obstacle_id >= 0 ? static_cast<geometry::ObstacleId>(truth.closest.obstacle_id)
                                     : 0;
  report.closest_p_W = truth.closest.p_W;
  report.min_clearance_source =
      "ground truth: the robot's true link solids against the scene's true meshes and the floor "
      "(GJK, Embree BVH), every cycle";
}

}  // namespace hurdle::pipeline
