#pragma once

/// @file
/// The robot's collision model (SSVs per segment, self-collision pairs) and its true geometry
/// (boxes and cylinders per segment, for ground-truth checks), read from a JSON file beside
/// the URDF (walking/models/lola_collision.json).

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "geometry/collision_environment.hpp"
#include "geometry/ssv.hpp"
#include "walking/robot_model.hpp"

namespace hurdle::walking {

/// A solid of a segment's true geometry, in the segment's body frame B.
struct TrueSolid {
  enum class Kind { kBox, kCylinder };
  Kind kind = Kind::kBox;
  /// Box: centre and axes. Cylinder: centre, axis along the frame's z.
  Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();
  /// Box: full edge lengths along x, y, z. Cylinder: (radius, radius, length).
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  /// Points on the solid's surface (corners and edge/rim samples) in B, for enclosure checks.
  std::vector<Eigen::Vector3d> surface_points(int per_edge = 8) const;
};

/// A segment: a rigid body of the model with its SSVs and true solids in the body frame.
struct CollisionSegment {
  std::string body_name;
  int body = -1;  ///< index into the RobotModel's bodies
  std::vector<geometry::Ssv> ssvs_B;
  std::vector<TrueSolid> solids_B;
};

struct CollisionModel {
  std::vector<CollisionSegment> segments;
  /// Self-collision pairs (indices into segments): never adjacent bodies.
  std::vector<std::pair<int, int>> self_pairs;

  /// Reads the JSON model for `robot`. Throws std::runtime_error naming the file, the entry and
  /// what was expected: unknown bodies, malformed SSVs or solids, pairs of unknown, equal or
  /// directly connected segments.
  static CollisionModel from_json_file(const std::string& path, const RobotModel& robot);
  static CollisionModel from_json_string(const std::string& text, const std::string& source,
                                         const RobotModel& robot);

  /// Index of the segment on the named body; throws std::out_of_range.
  int segment_index(const std::string& body_name) const;

  /// A collision environment holding every segment (in this order) and the self pairs.
  geometry::CollisionEnvironment make_environment(
      const geometry::CollisionEnvironment::Options& options) const;
};

}  // namespace hurdle::walking
