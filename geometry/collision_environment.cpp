#include "geometry/collision_environment.hpp"

#include <algorithm>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <Eigen/Eigenvalues>

namespace hurdle::geometry {
namespace {

using Eigen::Vector3d;

std::string id_text(ObstacleId id) { return std::to_string(id); }

const PairDistance* closest_evaluated(const std::vector<PairDistance>& pairs) {
  const PairDistance* best = nullptr;
  for (const auto& p : pairs) {
    if (p.evaluated && (best == nullptr || p.closest.distance < best->closest.distance)) best = &p;
  }
  return best;
}

// Marks a pair as culled with a lower bound on its distance.
void set_culled(PairDistance& out, double lower_bound) {
  out.evaluated = false;
  out.ssv = -1;
  out.other_ssv = -1;
  out.closest.distance = lower_bound;
  out.closest.core_distance = std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

BoundingSphere bounding_sphere(std::span<const Ssv> ssvs) {
  if (ssvs.empty())
    throw std::invalid_argument("bounding_sphere: expected at least one SSV, got 0");
  Vector3d lo = Vector3d::Constant(std::numeric_limits<double>::infinity());
  Vector3d hi = -lo;
  for (const Ssv& s : ssvs) {
    for (int i = 0; i < s.vertex_count(); ++i) {
      lo = lo.cwiseMin(s.vertex(i) - Vector3d::Constant(s.radius()));
      hi = hi.cwiseMax(s.vertex(i) + Vector3d::Constant(s.radius()));
    }
  }
  const Vector3d c = 0.5 * (lo + hi);
  double r = 0.0;
  for (const Ssv& s : ssvs) {
    for (int i = 0; i < s.vertex_count(); ++i)
      r = std::max(r, (s.vertex(i) - c).norm() + s.radius());
  }
  return {c, r};
}

Ssv bounding_line(std::span<const BoundingSphere> spheres) {
  if (spheres.empty())
    throw std::invalid_argument("bounding_line: expected at least one sphere, got 0");
  Vector3d mean = Vector3d::Zero();
  for (const auto& s : spheres) mean += s.center;
  mean /= static_cast<double>(spheres.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& s : spheres) {
    const Vector3d d = s.center - mean;
    cov += d * d.transpose();
  }
  Vector3d axis = Vector3d::UnitZ();
  if (cov.trace() > 0.0) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    eig.computeDirect(cov);
    axis = eig.eigenvectors().col(2).normalized();  // eigenvalues ascend
    if (!axis.allFinite()) axis = Vector3d::UnitZ();
  }
  double t_min = std::numeric_limits<double>::infinity();
  double t_max = -t_min;
  for (const auto& s : spheres) {
    const double t = axis.dot(s.center - mean);
    t_min = std::min(t_min, t);
    t_max = std::max(t_max, t);
  }
  // Every centre projects between the ends, so its distance to the axis segment is its
  // perpendicular distance.
  double r = 0.0;
  for (const auto& s : spheres) {
    const Vector3d d = s.center - mean;
    r = std::max(r, (d - axis * axis.dot(d)).norm() + s.radius);
  }
  return Ssv::line(mean + axis * t_min, mean + axis * t_max, r);
}

const PairDistance* CollisionResult::closest_self_pair() const {
  return closest_evaluated(self_pairs);
}

const PairDistance* CollisionResult::closest_obstacle_pair() const {
  return closest_evaluated(obstacle_pairs);
}

void CollisionEnvironment::Options::validate() const {
  auto check = [](const char* name, double v) {
    if (!std::isfinite(v) || v < 0.0) {
      std::ostringstream s;
      s << "CollisionEnvironment::Options: " << name << " must be finite and >= 0 m, got " << v;
      throw std::invalid_argument(s.str());
    }
  };
  check("self_activation_distance", self_activation_distance);
  check("obstacle_activation_distance", obstacle_activation_distance);
}

CollisionEnvironment::CollisionEnvironment(const Options& options) : options_(options) {
  options_.validate();
}

int CollisionEnvironment::add_segment(std::string name, std::vector<Ssv> ssvs_S) {
  if (ssvs_S.empty()) {
    throw std::invalid_argument("CollisionEnvironment::add_segment: segment '" + name +
                                "' needs at least one SSV, got 0");
  }
  const BoundingSphere sphere = bounding_sphere(ssvs_S);
  const int first = total_ssvs_;
  total_ssvs_ += static_cast<int>(ssvs_S.size());
  segments_.push_back({std::move(name), std::move(ssvs_S), sphere, first});
  return static_cast<int>(segments_.size()) - 1;
}

void CollisionEnvironment::add_self_pair(int segment_a, int segment_b) {
  const int n = segment_count();
  if (segment_a < 0 || segment_a >= n || segment_b < 0 || segment_b >= n) {
    throw std::invalid_argument("CollisionEnvironment::add_self_pair: segments must be in [0, " +
                                std::to_string(n) + "), got " + std::to_string(segment_a) +
                                " and " + std::to_string(segment_b));
  }
  if (segment_a == segment_b) {
    throw std::invalid_argument(
        "CollisionEnvironment::add_self_pair: a segment cannot collide "
        "with itself, got " +
        std::to_string(segment_a) + " twice");
  }
  for (const auto& [a, b] : self_pairs_) {
    if ((a == segment_a && b == segment_b) || (a == segment_b && b == segment_a)) {
      throw std::invalid_argument("CollisionEnvironment::add_self_pair: pair (" +
                                  std::to_string(segment_a) + ", " + std::to_string(segment_b) +
                                  ") already added");
    }
  }
  self_pairs_.emplace_back(segment_a, segment_b);
}

void CollisionEnvironment::set_obstacle_segments(std::vector<int> segments) {
  for (int s : segments) {
    if (s < 0 || s >= segment_count()) {
      throw std::invalid_argument(
          "CollisionEnvironment::set_obstacle_segments: segments must be "
          "in [0, " +
          std::to_string(segment_count()) + "), got " + std::to_string(s));
    }
  }
  std::sort(segments.begin(), segments.end());
  segments.erase(std::unique(segments.begin(), segments.end()), segments.end());
  obstacle_segments_ = std::move(segments);
  obstacle_segments_set_ = true;
}

int CollisionEnvironment::obstacle_segment_count() const {
  return obstacle_segments_set_ ? static_cast<int>(obstacle_segments_.size()) : segment_count();
}

std::vector<CollisionEnvironment::Obstacle>::const_iterator CollisionEnvironment::find(
    ObstacleId id) const {
  return std::find_if(obstacles_.begin(), obstacles_.end(),
                      [id](const Obstacle& o) { return o.id == id; });
}

void CollisionEnvironment::add_obstacle(ObstacleId id, std::vector<Ssv> ssvs_W) {
  if (find(id) != obstacles_.end()) {
    throw std::invalid_argument("CollisionEnvironment::add_obstacle: obstacle " + id_text(id) +
                                " already exists; use update_obstacle");
  }
  if (ssvs_W.empty()) {
    throw std::invalid_argument("CollisionEnvironment::add_obstacle: obstacle " + id_text(id) +
                                " needs at least one SSV, got 0");
  }
  const BoundingSphere sphere = bounding_sphere(ssvs_W);
  obstacles_.push_back({id, std::move(ssvs_W), sphere});
}

void CollisionEnvironment::update_obstacle(ObstacleId id, std::vector<Ssv> ssvs_W) {
  auto it = find(id);
  if (it == obstacles_.end()) {
    throw std::out_of_range("CollisionEnvironment::update_obstacle: no obstacle with id " +
                            id_text(id));
  }
  if (ssvs_W.empty()) {
    throw std::invalid_argument("CollisionEnvironment::update_obstacle: obstacle " + id_text(id) +
                                " needs at least one SSV, got 0");
  }
  auto& o = obstacles_[static_cast<std::size_t>(it - obstacles_.begin())];
  o.sphere_W = bounding_sphere(ssvs_W);
  o.ssvs_W = std::move(ssvs_W);
}

void CollisionEnvironment::remove_obstacle(ObstacleId id) {
  auto it = find(id);
  if (it == obstacles_.end()) {
    throw std::out_of_range("CollisionEnvironment::remove_obstacle: no obstacle with id " +
                            id_text(id));
  }
  obstacles_.erase(it);
}

bool CollisionEnvironment::has_obstacle(ObstacleId id) const {
  return find(id) != obstacles_.end();
}

const std::vector<Ssv>& CollisionEnvironment::obstacle_ssvs(ObstacleId id) const {
  auto it = find(id);
  if (it == obstacles_.end()) {
    throw std::out_of_range("CollisionEnvironment::obstacle_ssvs: no obstacle with id " +
                            id_text(id));
  }
  return it->ssvs_W;
}

const std::string& CollisionEnvironment::segment_name(int segment) const {
  return segments_.at(static_cast<std::size_t>(segment)).name;
}

const std::vector<Ssv>& CollisionEnvironment::segment_ssvs(int segment) const {
  return segments_.at(static_cast<std::size_t>(segment)).ssvs_S;
}

std::vector<ObstacleId> CollisionEnvironment::obstacle_ids() const {
  std::vector<ObstacleId> ids;
  ids.reserve(obstacles_.size());
  for (const auto& o : obstacles_) ids.push_back(o.id);
  return ids;
}

void CollisionEnvironment::evaluate_pair(std::span<const Ssv> a, std::span<const Ssv> b,
                                         PairDistance& out, CollisionResult& result) const {
  out.evaluated = true;
  out.closest.distance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t j = 0; j < b.size(); ++j) {
      const SsvDistance d = distance(a[i], b[j]);
      if (d.distance < out.closest.distance) {
        out.closest = d;
        out.ssv = static_cast<int>(i);
        out.other_ssv = static_cast<int>(j);
      }
    }
  }
  result.ssv_pairs_evaluated += static_cast<int>(a.size() * b.size());
  ++result.pairs_evaluated;
}

void CollisionEnvironment::evaluate(std::span<const Eigen::Isometry3d> X_WS,
                                    CollisionResult& result) const {
  if (X_WS.size() != segments_.size()) {
    throw std::invalid_argument("CollisionEnvironment::evaluate: expected " +
                                std::to_string(segments_.size()) + " segment poses, got " +
                                std::to_string(X_WS.size()));
  }
  const int n_obstacle_segments = obstacle_segment_count();
  result.posed_ssvs.resize(static_cast<std::size_t>(total_ssvs_));
  result.posed_spheres.resize(segments_.size());
  result.self_pairs.resize(self_pairs_.size());
  result.obstacle_pairs.resize(obstacles_.size() * static_cast<std::size_t>(n_obstacle_segments));
  result.obstacles_culled = 0;
  result.pairs_evaluated = 0;
  result.ssv_pairs_evaluated = 0;

  for (std::size_t i = 0; i < segments_.size(); ++i) {
    const Segment& seg = segments_[i];
    const Eigen::Isometry3d& X = X_WS[i];
    for (std::size_t k = 0; k < seg.ssvs_S.size(); ++k) {
      result.posed_ssvs[static_cast<std::size_t>(seg.first_ssv) + k] = seg.ssvs_S[k].transformed(X);
    }
    result.posed_spheres[i] = {X * seg.sphere_S.center, seg.sphere_S.radius};
  }
  auto posed = [&](int segment) {
    const Segment& seg = segments_[static_cast<std::size_t>(segment)];
    return std::span<const Ssv>(result.posed_ssvs.data() + seg.first_ssv, seg.ssvs_S.size());
  };
  auto sphere_gap = [](const BoundingSphere& a, const BoundingSphere& b) {
    return (a.center - b.center).norm() - a.radius - b.radius;
  };

  for (std::size_t p = 0; p < self_pairs_.size(); ++p) {
    const auto [a, b] = self_pairs_[p];
    PairDistance& out = result.self_pairs[p];
    out.segment = a;
    out.other = b;
    out.obstacle_id = 0;
    const double gap = sphere_gap(result.posed_spheres[static_cast<std::size_t>(a)],
                                  result.posed_spheres[static_cast<std::size_t>(b)]);
    if (options_.culling && gap > options_.self_activation_distance) {
      set_culled(out, gap);
    } else {
      evaluate_pair(posed(a), posed(b), out, result);
    }
  }

  if (segments_.empty()) return;
  result.bounding_line = bounding_line(result.posed_spheres);
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    const Obstacle& obstacle = obstacles_[k];
    const double bbl_gap =
        distance(result.bounding_line, Ssv::point(obstacle.sphere_W.center, 0.0)).distance -
        obstacle.sphere_W.radius;
    const bool culled = options_.culling && bbl_gap > options_.obstacle_activation_distance;
    if (culled) ++result.obstacles_culled;
    for (int j = 0; j < n_obstacle_segments; ++j) {
      const int s = obstacle_segments_set_ ? obstacle_segments_[static_cast<std::size_t>(j)] : j;
      PairDistance& out = result.obstacle_pairs[k * static_cast<std::size_t>(n_obstacle_segments) +
                                                static_cast<std::size_t>(j)];
      out.segment = s;
      out.other = static_cast<int>(k);
      out.obstacle_id = obstacle.id;
      if (culled) {
        set_culled(out, bbl_gap);
        continue;
      }
      const double gap =
          sphere_gap(result.posed_spheres[static_cast<std::size_t>(s)], obstacle.sphere_W);
      if (options_.culling && gap > options_.obstacle_activation_distance) {
        set_culled(out, gap);
      } else {
        evaluate_pair(posed(s), obstacle.ssvs_W, out, result);
      }
    }
  }
}

}  // namespace hurdle::geometry
