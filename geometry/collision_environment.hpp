#pragma once

/// @file
/// The collision environment of the paper (section III-A): robot segments, obstacles and
/// collision pairs, evaluated for the segments' poses with hierarchical culling (III-C-2).

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "geometry/distance.hpp"
#include "geometry/ssv.hpp"

namespace hurdle::geometry {

/// Obstacle identifiers are chosen by the caller (perception's track ids).
using ObstacleId = std::uint64_t;

/// A sphere bounding a set of SSVs.
struct BoundingSphere {
  Eigen::Vector3d center;
  double radius;
};

/// A sphere enclosing every SSV of the set (centre of their AABB). Throws on an empty set.
BoundingSphere bounding_sphere(std::span<const Ssv> ssvs);

/// The shortest distance of one collision pair: a segment against another segment (self
/// collision) or against an obstacle. All points in the world frame W.
struct PairDistance {
  int segment = -1;  ///< index of the first segment
  /// Index of the second segment (self pairs) or position of the obstacle in obstacle order.
  int other = -1;
  ObstacleId obstacle_id = 0;  ///< the obstacle's id (obstacle pairs only)
  /// True when the pair's SSVs were evaluated. False when bounding volumes proved the pair
  /// farther apart than the activation distance: then `closest.distance` is that lower bound
  /// and the witness fields are not meaningful.
  bool evaluated = false;
  int ssv = -1;        ///< index of the closest SSV within the segment (evaluated pairs)
  int other_ssv = -1;  ///< index of the closest SSV within the other segment or obstacle
  /// The closest SSV pair, A = the segment, B = the other segment or obstacle.
  SsvDistance closest{};
};

/// Result and workspace of CollisionEnvironment::evaluate(). Reuse one across cycles: once it
/// has the environment's size, evaluate() allocates nothing.
struct CollisionResult {
  std::vector<PairDistance> self_pairs;  ///< one per self-collision pair, in the order added
  std::vector<PairDistance>
      obstacle_pairs;  ///< obstacle-major: every obstacle segment per obstacle
  /// The line-SSV bounding the whole posed robot (BBL), in W.
  Ssv bounding_line;
  int obstacles_culled = 0;     ///< obstacles farther than the activation distance from the BBL
  int pairs_evaluated = 0;      ///< collision pairs whose SSVs were evaluated
  int ssv_pairs_evaluated = 0;  ///< SSV-SSV distance computations done
  /// The evaluated self pair of least distance, or nullptr if none was evaluated.
  const PairDistance* closest_self_pair() const;
  /// The evaluated obstacle pair of least distance, or nullptr if none was evaluated.
  const PairDistance* closest_obstacle_pair() const;

  // Workspace: the segments' SSVs and bounding spheres posed in W.
  std::vector<Ssv> posed_ssvs;
  std::vector<BoundingSphere> posed_spheres;
};

/// Robot segments (rigid bodies holding SSVs in their own frame S), obstacles (SSVs in W,
/// added, updated and removed at run time by id) and the collision pairs between them.
///
/// Self pairs are listed explicitly; every obstacle forms a pair with each of the obstacle
/// segments (by default all segments). evaluate() computes every pair's shortest distance for
/// given segment poses X_WS. Culling: an obstacle whose bounding sphere is farther than the
/// obstacle activation distance from the BBL (one line-SSV around the whole posed robot) has none
/// of its pairs evaluated; any pair whose bounding spheres are farther apart than its activation
/// distance is not evaluated either. Culling never changes the distance of a pair that is within
/// its activation distance.
class CollisionEnvironment {
 public:
  struct Options {
    /// Pairs farther apart than this [m] may be culled (the cost's activation distance d_a).
    double self_activation_distance = 0.05;
    double obstacle_activation_distance = 0.30;
    /// False: evaluate every pair fully (for cross-checks).
    bool culling = true;
    /// Throws std::invalid_argument naming the bad field.
    void validate() const;
  };

  CollisionEnvironment() = default;
  explicit CollisionEnvironment(const Options& options);

  const Options& options() const { return options_; }

  /// Adds a rigid segment with its SSVs in its frame S; returns its index. Throws on no SSVs.
  int add_segment(std::string name, std::vector<Ssv> ssvs_S);
  /// Declares a self-collision pair. Throws on equal, unknown or already paired segments.
  void add_self_pair(int segment_a, int segment_b);
  /// The segments that obstacles are checked against (default: all). Throws on unknown ones.
  void set_obstacle_segments(std::vector<int> segments);

  /// Adds an obstacle with SSVs in W. Throws if the id exists or `ssvs_W` is empty.
  void add_obstacle(ObstacleId id, std::vector<Ssv> ssvs_W);
  /// Replaces an obstacle's SSVs. Throws if the id is unknown or `ssvs_W` is empty.
  void update_obstacle(ObstacleId id, std::vector<Ssv> ssvs_W);
  /// Removes an obstacle. Throws std::out_of_range if the id is unknown.
  void remove_obstacle(ObstacleId id);
  bool has_obstacle(ObstacleId id) const;
  /// The obstacle's SSVs in W. Throws std::out_of_range if the id is unknown.
  const std::vector<Ssv>& obstacle_ssvs(ObstacleId id) const;

  int segment_count() const { return static_cast<int>(segments_.size()); }
  const std::string& segment_name(int segment) const;
  const std::vector<Ssv>& segment_ssvs(int segment) const;
  int self_pair_count() const { return static_cast<int>(self_pairs_.size()); }
  int obstacle_count() const { return static_cast<int>(obstacles_.size()); }
  int obstacle_segment_count() const;
  /// Ids in obstacle order (the order of CollisionResult::obstacle_pairs).
  std::vector<ObstacleId> obstacle_ids() const;

  /// Evaluates every collision pair for the segment poses X_WS (one per segment). Throws
  /// std::invalid_argument if the number of poses is wrong. Allocation-free once `result` has
  /// this environment's size.
  void evaluate(std::span<const Eigen::Isometry3d> X_WS, CollisionResult& result) const;

 private:
  struct Segment {
    std::string name;
    std::vector<Ssv> ssvs_S;
    BoundingSphere sphere_S;
    int first_ssv;  // offset into CollisionResult::posed_ssvs
  };
  struct Obstacle {
    ObstacleId id;
    std::vector<Ssv> ssvs_W;
    BoundingSphere sphere_W;
  };

  std::vector<Obstacle>::const_iterator find(ObstacleId id) const;
  void evaluate_pair(std::span<const Ssv> a, std::span<const Ssv> b, PairDistance& out,
                     CollisionResult& result) const;

  Options options_;
  std::vector<Segment> segments_;
  std::vector<std::pair<int, int>> self_pairs_;
  std::vector<Obstacle> obstacles_;
  std::vector<int> obstacle_segments_;
  bool obstacle_segments_set_ = false;
  int total_ssvs_ = 0;
};

/// The line-SSV enclosing a set of spheres: axis along their centres' principal direction,
/// between the extreme projections, radius the largest distance of a sphere's surface from the
/// axis. Throws on an empty set.
Ssv bounding_line(std::span<const BoundingSphere> spheres);

}  // namespace hurdle::geometry
