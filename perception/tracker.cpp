#include "perception/tracker.hpp"

#include "geometry/check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unordered_set>

#include "perception/obstacle_fit.hpp"

namespace hurdle::perception {
namespace {

using Eigen::Vector3d;

// Merges points into 1 cm cells (one point per cell), capped.
void merge_cells(std::vector<Vector3d>& into, const std::vector<Vector3d>& more, int max_points) {
  std::unordered_set<long long> cells;
  auto key = [](const Vector3d& p) {
    const long long x = static_cast<long long>(std::floor(p.x() * 100.0)) & 0x1FFFFF;
    const long long y = static_cast<long long>(std::floor(p.y() * 100.0)) & 0x1FFFFF;
    const long long z = static_cast<long long>(std::floor(p.z() * 100.0)) & 0x1FFFFF;
    return (x << 42) | (y << 21) | z;
  };
  std::vector<Vector3d> out;
  const std::vector<Vector3d>* sets[2] = {&more, &into};  // the newest view first
  for (const std::vector<Vector3d>* set : sets) {
    for (const auto& p : *set) {
      if (static_cast<int>(out.size()) >= max_points) break;
      if (cells.insert(key(p)).second) out.push_back(p);
    }
  }
  into = std::move(out);
}

// Least-squares slope of the centres over time (horizontal only); zero with fewer than three.
Vector3d fit_velocity(const std::vector<std::pair<double, Vector3d>>& h) {
  if (h.size() < 3) return Vector3d::Zero();
  double mt = 0.0;
  Vector3d mc = Vector3d::Zero();
  for (const auto& [t, c] : h) {
    mt += t;
    mc += c;
  }
  mt /= static_cast<double>(h.size());
  mc /= static_cast<double>(h.size());
  double stt = 0.0;
  Vector3d stc = Vector3d::Zero();
  for (const auto& [t, c] : h) {
    stt += (t - mt) * (t - mt);
    stc += (t - mt) * (c - mc);
  }
  if (!(stt > 0.0)) return Vector3d::Zero();
  Vector3d v = stc / stt;
  v.z() = 0.0;
  return v;
}

// The merged views through the detector's recipe, on the frame's floor, with the margin of the
// farthest view merged.
void refit(TrackedObstacle& t, const FloorPlane& floor, const FitOptions& options) {
  if (t.cloud.empty()) return;
  ObstaclePoints in;
  in.measured = t.cloud;
  in.strip = t.strip;
  in.unseen = t.unseen;
  in.range = t.range;
  const ObstacleFit fit = fit_obstacle(in, floor, options);
  t.ssvs = fit.ssvs;
  t.kind = fit.kind;
  t.volume = fit.volume;
  t.box = fit.box;
  t.points = static_cast<int>(t.cloud.size());
}

}  // namespace

void TrackerOptions::validate() const {
  auto check = [](const char* name, double v, double lo, double hi) {
    geometry::check_in_range("TrackerOptions", name, v, lo, hi);
  };
  check("association_distance", association_distance, 0.0, 100.0);
  check("confirm_after", confirm_after, 1, 1000);
  check("remove_after", remove_after, 1, 1000);
  check("keep_near_feet", keep_near_feet, 0.0, 100.0);
  check("moving_speed", moving_speed, 0.0, 100.0);
  fit.validate();
  check("max_points", max_points, 10, 1e7);
}

ObstacleTracker::ObstacleTracker(const TrackerOptions& options) : options_(options) {
  options_.validate();
}

void EnvironmentUpdate::apply(geometry::CollisionEnvironment& env) const {
  for (geometry::ObstacleId id : removed) {
    if (env.has_obstacle(id)) env.remove_obstacle(id);
  }
  for (const auto& t : added) env.add_obstacle(t.id, t.ssvs);
  for (const auto& t : changed) env.update_obstacle(t.id, t.ssvs);
}

std::vector<TrackedObstacle> ObstacleTracker::environment() const {
  std::vector<TrackedObstacle> out;
  for (const auto& t : tracks_) {
    if (t.confirmed) out.push_back(t);
  }
  return out;
}

EnvironmentUpdate ObstacleTracker::update(const FrameObstacles& frame) {
  EnvironmentUpdate up;
  up.timestamp = frame.timestamp;
  const double dt = started_ ? std::max(0.0, frame.timestamp - last_time_) : 0.0;
  started_ = true;
  last_time_ = frame.timestamp;

  // Greedy association: nearest (predicted track centre, detection centre) pairs first.
  struct Pair {
    double d;
    std::size_t track, detection;
  };
  std::vector<Pair> pairs;
  for (std::size_t t = 0; t < tracks_.size(); ++t) {
    const Vector3d predicted = tracks_[t].box.center + tracks_[t].velocity * dt;
    for (std::size_t k = 0; k < frame.obstacles.size(); ++k) {
      const double d = (predicted - frame.obstacles[k].box.center).head<2>().norm();
      if (d <= options_.association_distance) pairs.push_back({d, t, k});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
  std::vector<int> track_of(frame.obstacles.size(), -1);
  std::vector<bool> track_seen(tracks_.size(), false);
  for (const Pair& p : pairs) {
    if (track_seen[p.track] || track_of[p.detection] >= 0) continue;
    track_seen[p.track] = true;
    track_of[p.detection] = static_cast<int>(p.track);
  }

  // Update the associated tracks.
  for (std::size_t k = 0; k < frame.obstacles.size(); ++k) {
    const DetectedObstacle& det = frame.obstacles[k];
    if (track_of[k] < 0) continue;
    TrackedObstacle& t = tracks_[static_cast<std::size_t>(track_of[k])];
    t.history.emplace_back(frame.timestamp, det.box.center);
    if (t.history.size() > 15) t.history.erase(t.history.begin());
    t.velocity = fit_velocity(t.history);
    const bool moving = t.velocity.norm() > options_.moving_speed;
    if (moving || det.cloud.empty()) {
      t.ssvs = det.ssvs;  // a moving obstacle: the newest view
      t.kind = det.kind;
      t.volume = det.volume;
      t.box = det.box;
      t.points = det.points;
      t.cloud = det.cloud;
      t.strip = det.strip;
      t.unseen = det.unseen;
      t.range = det.range;
    } else {
      merge_cells(t.cloud, det.cloud, options_.max_points);
      t.strip = det.strip;
      t.unseen = det.unseen;
      t.range = std::max(t.range, det.range);
      refit(t, frame.floor, options_.fit);
    }
    ++t.hits;
    t.misses = 0;
    t.last_seen = frame.timestamp;
    if (!t.confirmed && t.hits >= options_.confirm_after) {
      t.confirmed = true;
      up.added.push_back(t);
    } else if (t.confirmed) {
      up.changed.push_back(t);
    }
  }
  // New tracks.
  for (std::size_t k = 0; k < frame.obstacles.size(); ++k) {
    if (track_of[k] >= 0) continue;
    const DetectedObstacle& det = frame.obstacles[k];
    TrackedObstacle t;
    t.id = next_id_++;
    t.ssvs = det.ssvs;
    t.kind = det.kind;
    t.volume = det.volume;
    t.box = det.box;
    t.points = det.points;
    t.cloud = det.cloud;
    t.strip = det.strip;
    t.unseen = det.unseen;
    t.range = det.range;
    if (!t.cloud.empty()) merge_cells(t.cloud, {}, options_.max_points);
    t.hits = 1;
    t.last_seen = frame.timestamp;
    t.history.emplace_back(frame.timestamp, det.box.center);
    if (options_.confirm_after <= 1) {
      t.confirmed = true;
      up.added.push_back(t);
    }
    tracks_.push_back(std::move(t));
  }
  // Unseen tracks: kept near the feet, otherwise removed after remove_after misses. Moving
  // ones are predicted forward.
  const Vector3d foot = frame.X_WC.translation();
  std::vector<TrackedObstacle> kept;
  for (std::size_t t = 0; t < tracks_.size(); ++t) {
    TrackedObstacle& tr = tracks_[t];
    if (t < track_seen.size() && !track_seen[t]) {
      const bool moving = tr.velocity.norm() > options_.moving_speed;
      if (moving) {  // predicted forward; static ones stay where they were seen
        tr.box.center += tr.velocity * dt;
        Eigen::Isometry3d shift = Eigen::Isometry3d::Identity();
        shift.translation() = tr.velocity * dt;
        for (auto& s : tr.ssvs) s = s.transformed(shift);
        for (auto& p : tr.cloud) p += tr.velocity * dt;
        for (auto& p : tr.strip) p += tr.velocity * dt;
        for (auto& p : tr.unseen) p += tr.velocity * dt;
      }
      const bool near_feet =
          !moving && (tr.box.center - foot).head<2>().norm() < options_.keep_near_feet;
      if (!near_feet) ++tr.misses;
      if (tr.misses >= options_.remove_after) {
        if (tr.confirmed) up.removed.push_back(tr.id);
        continue;
      }
      if (moving && tr.confirmed) up.changed.push_back(tr);
    }
    kept.push_back(std::move(tr));
  }
  tracks_ = std::move(kept);
  return up;
}

}  // namespace hurdle::perception
