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

// Points farther than this from the origin of W [m] are left out of the cell maps: their cell
// indices (1 mm cells at the finest) would not fit an int. The detector never gives such points
// (Frame::validate bounds the camera pose, DetectorOptions the range); other sources may.
constexpr double kMaxCellCoordinate = 1e5;
bool in_cell_range(const Vector3d& p) {
  return p.allFinite() && p.cwiseAbs().maxCoeff() < kMaxCellCoordinate;
}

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
      if (in_cell_range(p) && cells.insert(key(p)).second) out.push_back(p);
    }
  }
  into = std::move(out);
}

// Least-squares slope of values over time, and its standard error; zero with fewer than three
// or no spread in time.
struct Slope {
  double value = 0.0, error = 0.0;
};
template <class Value>
Slope slope(const std::vector<TrackedObstacle::Sighting>& h, Value value) {
  if (h.size() < 3) return {};
  const double n = static_cast<double>(h.size());
  double mt = 0.0, mv = 0.0;
  for (const auto& s : h) {
    mt += s.t;
    mv += value(s);
  }
  mt /= n;
  mv /= n;
  double stt = 0.0, stv = 0.0;
  for (const auto& s : h) {
    stt += (s.t - mt) * (s.t - mt);
    stv += (s.t - mt) * (value(s) - mv);
  }
  if (!(stt > 0.0)) return {};
  Slope out;
  out.value = stv / stt;
  double rss = 0.0;
  for (const auto& s : h) {
    const double e = value(s) - mv - out.value * (s.t - mt);
    rss += e * e;
  }
  out.error = std::sqrt(rss / (n - 2.0) / stt);
  return out;
}

// Horizontal velocity from the views' extremes. A partial view (cut by the image border, the
// floor cut, faces turning out of sight as the camera walks by) moves its centre and one extreme
// while the obstacle stands still; a moving obstacle moves both alike. Per W axis: the mean slope
// of the near and the far extreme, taken only where the full extent is consistent (it changes by
// at most half that speed: otherwise the view grew or shrank, and nothing says the obstacle
// moved) and the slope is beyond three standard errors (the least-squares fit's, from its
// residuals: within them it is noise, not motion).
Vector3d fit_velocity(const std::vector<TrackedObstacle::Sighting>& h) {
  Vector3d v = Vector3d::Zero();
  for (int a = 0; a < 2; ++a) {
    const Slope lo = slope(h, [a](const TrackedObstacle::Sighting& s) { return s.lo[a]; });
    const Slope hi = slope(h, [a](const TrackedObstacle::Sighting& s) { return s.hi[a]; });
    const double mean = 0.5 * (lo.value + hi.value);
    const bool consistent = std::abs(hi.value - lo.value) <= 0.5 * std::abs(mean);
    if (consistent && std::abs(mean) > 3.0 * std::max(lo.error, hi.error)) v[a] = mean;
  }
  return v;
}

// A detection's W-axis extremes: the 2nd and 98th percentiles of its points' x and y (a point
// or two of noise at the silhouette does not move them), else its box's footprint corners.
TrackedObstacle::Sighting sighting(double t, const DetectedObstacle& det) {
  const geometry::GravityAlignedBox& box = det.box;
  TrackedObstacle::Sighting s;
  s.t = t;
  s.center = box.center;
  if (det.cloud.size() >= 20) {
    std::vector<double> v(det.cloud.size());
    for (int a = 0; a < 2; ++a) {
      for (std::size_t i = 0; i < v.size(); ++i) v[i] = det.cloud[i][a];
      const auto at = [&](double q) {
        auto it = v.begin() + static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1));
        std::nth_element(v.begin(), it, v.end());
        return *it;
      };
      s.lo[a] = at(0.02);
      s.hi[a] = at(0.98);
    }
    return s;
  }
  const double c = std::cos(box.yaw), sn = std::sin(box.yaw);
  const double ex = 0.5 * (std::abs(c * box.size.x()) + std::abs(sn * box.size.y()));
  const double ey = 0.5 * (std::abs(sn * box.size.x()) + std::abs(c * box.size.y()));
  s.lo = Eigen::Vector2d(box.center.x() - ex, box.center.y() - ey);
  s.hi = Eigen::Vector2d(box.center.x() + ex, box.center.y() + ey);
  return s;
}

// Drops the points the frame saw past (space carving), or saw the floor past (with its floor);
// returns how many.
std::size_t carve(std::vector<Vector3d>& unseen, const SeenDepth& seen, const TrackerOptions& o,
                  const FloorPlane* floor = nullptr) {
  return std::erase_if(unseen, [&](const Vector3d& p) {
    return seen.sees_past(p, o.carve_margin, o.fit.noise_sigma_per_z2) ||
           (floor && o.carve_floor_band > 0.0 &&
            seen.sees_floor_past(p, *floor, o.carve_floor_band, o.fit.noise_sigma_per_z2));
  });
}

std::int64_t cell_key(const Eigen::Vector3i& c) {
  const std::int64_t x = static_cast<std::int64_t>(c.x()) & 0x1FFFFF;
  const std::int64_t y = static_cast<std::int64_t>(c.y()) & 0x1FFFFF;
  const std::int64_t z = static_cast<std::int64_t>(c.z()) & 0x1FFFFF;
  return (x << 42) | (y << 21) | z;
}

// The merged or fused views through the detector's recipe, on the frame's floor, with the
// margin of TrackedObstacle::range.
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
  check("carve_margin", carve_margin, 0.0, 10.0);
  check("carve_floor_band", carve_floor_band, 0.0, 0.2);
  check("carve_views", carve_views, 0, 300);
  check("fusion_cell", fusion_cell, 1e-3, 1.0);
  check("fusion_min_views", fusion_min_views, 1, 1000);
  check("fusion_min_view_fraction", fusion_min_view_fraction, 0.0, 1.0);
}

// Projective truncated signed distance (Curless and Levoy 1996; Newcombe et al. 2011,
// KinectFusion): a cell along the ray of a point measured at range r from the camera holds
// r - (its distance along that ray), positive in front of the surface, within the truncation mu
// on both sides; the views' values are averaged with weights 1 / sigma(r)^2, the depth noise's
// variance at that range (Khoshelham and Elberink 2012: sigma = 1.425e-3 z^2 for the Kinect).
// The truncation mu is four sigma and at least three cells (3 cm, which also spans the Kinect's
// disparity step at 2 m, 1.3 cm) and at most 32 cells.
void ObstacleTracker::fuse_view(TrackedObstacle& t, const std::vector<Vector3d>& points_W,
                                const Vector3d& camera_W) {
  FusionGrid& grid = grids_[t.id];
  const double h = options_.fusion_cell;
  const int view = t.views;
  for (const auto& p : points_W) {
    const Vector3d ray = p - camera_W;
    const double r = ray.norm();
    if (!(r > 1e-6) || !in_cell_range(p) || !in_cell_range(camera_W)) continue;
    const Vector3d d = ray / r;
    // Without a noise model, the floor of 2 mm keeps the weights finite and alike.
    const double sigma = std::max(0.002, options_.fit.noise_sigma_per_z2 * r * r);
    const float w = static_cast<float>(1.0 / (sigma * sigma));
    // At most 32 cells: beyond about 7 m of Kinect range the band stops growing, which bounds
    // the work per point (128 samples) whatever the range.
    const double mu = std::min(std::max(3.0 * h, 4.0 * sigma), 32.0 * h);
    std::int64_t previous = -1;
    for (double s = -mu; s <= mu; s += 0.5 * h) {
      const Eigen::Vector3i c = ((p + s * d) / h).array().floor().cast<int>();
      const std::int64_t key = cell_key(c);
      if (key == previous) continue;
      previous = key;
      const Vector3d centre = (c.cast<double>().array() + 0.5).matrix() * h;
      const double sdf = std::clamp(r - (centre - camera_W).dot(d), -mu, mu);
      FusionCell& cell = grid[key];
      cell.sdf_weighted += w * static_cast<float>(sdf);
      cell.weight += w;
      if (cell.last_view != view) {
        cell.last_view = view;
        ++cell.views;
      }
      cell.index = c;
    }
  }
  ++t.views;
  t.fused = false;
  if (t.views < options_.fusion_min_views) {
    merge_cells(t.cloud, points_W, options_.max_points);
    return;
  }
  // The surface: the zero crossings between neighbouring cells that enough views updated. Two
  // neighbours differ by at most one cell side in a projective distance; more is the clamp of
  // two surfaces' bands meeting, not a surface.
  std::vector<Vector3d> out;
  const int need = fusion_need(t);
  for (const auto& [key, a] : grid) {
    double fa = 0.0;
    if (!fused_value(a, need, fa)) continue;
    const Vector3d ca = (a.index.cast<double>().array() + 0.5).matrix() * h;
    for (int axis = 0; axis < 3; ++axis) {
      Eigen::Vector3i nb = a.index;
      ++nb[axis];
      const auto it = grid.find(cell_key(nb));
      double fb = 0.0;
      if (it == grid.end() || !fused_value(it->second, need, fb)) continue;
      if ((fa >= 0.0) == (fb >= 0.0) || std::abs(fa - fb) > 3.0 * h) continue;
      Vector3d x = ca;
      x[axis] += h * fa / (fa - fb);
      out.push_back(x);
      if (static_cast<int>(out.size()) >= options_.max_points) break;
    }
    if (static_cast<int>(out.size()) >= options_.max_points) break;
  }
  if (static_cast<int>(out.size()) < 10) {  // too little agreed yet: the views' cells
    merge_cells(t.cloud, points_W, options_.max_points);
    return;
  }
  t.cloud = std::move(out);
  t.fused = true;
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

int ObstacleTracker::fusion_need(const TrackedObstacle& t) const {
  return std::max(options_.fusion_min_views,
                  static_cast<int>(std::ceil(options_.fusion_min_view_fraction * t.views)));
}

bool ObstacleTracker::fused_value(const FusionCell& c, int need, double& f) {
  if (c.views < need || !(c.weight > 0.0f)) return false;
  f = c.sdf_weighted / c.weight;
  return true;
}

bool ObstacleTracker::fused_value(const FusionGrid& grid, const Eigen::Vector3i& cell, int need,
                                  double& f) {
  const auto it = grid.find(cell_key(cell));
  return it != grid.end() && fused_value(it->second, need, f);
}

// Walks each unseen point's ray back towards the camera through the fused cells (half a cell
// per sample, at most kWalk and 128 samples): the first fused cell decides. Fused in front of
// the surface by more than a cell side at the point itself: the views measured past it,
// carved. Fused behind the surface (negative): the walk goes on, and a fused cell in front of
// the surface nearer the camera means the ray crossed the surface before the point, carved
// (cells between them that too few views reached count as the surface's, seen less often;
// keeping the point where the step from the last cell behind is larger than fuse_view takes
// for a surface stopped the closed loop's exp2 in front of its prism). A walk that leaves the
// point through unfused cells and then meets free space keeps the point: the ray passed no
// surface the views agree on (the space behind an obstacle beyond its truncation band).
void ObstacleTracker::carve_by_fused_surface(std::vector<Vector3d>& unseen,
                                             const TrackedObstacle& t,
                                             const Vector3d& camera_W) const {
  const auto g = grids_.find(t.id);
  if (g == grids_.end() || !t.fused || unseen.empty() || !in_cell_range(camera_W)) return;
  const FusionGrid& grid = g->second;
  const double h = options_.fusion_cell;
  const int need = fusion_need(t);
  constexpr double kWalk = 0.5;  // [m] along the ray: bounds the work per point
  auto carved = [&](const Vector3d& p) {
    if (!in_cell_range(p)) return false;
    const Vector3d ray = camera_W - p;
    // At most 128 samples, as fuse_view's band: bounded work per point at any cell side.
    const double length = std::min({ray.norm(), kWalk, 64.0 * h});
    if (!(length > 0.0)) return false;
    const Vector3d d = ray.normalized();
    bool behind = false;  // passed a fused cell behind the surface
    std::int64_t previous = -1;
    for (double s = 0.0; s <= length; s += 0.5 * h) {
      const Eigen::Vector3i c = ((p + s * d) / h).array().floor().cast<int>();
      const std::int64_t key = cell_key(c);
      if (key == previous) continue;
      previous = key;
      double f = 0.0;
      if (!fused_value(grid, c, need, f)) continue;
      if (f < 0.0) {
        behind = true;
      } else if (behind) {
        return true;  // crossed the surface before reaching p
      } else {
        return s == 0.0 && f > h;  // p's own cell is free space in front of the surface
      }
    }
    return false;
  };
  unseen.erase(std::remove_if(unseen.begin(), unseen.end(), carved), unseen.end());
}

void ObstacleTracker::carve_by_recent_views(std::vector<Vector3d>& unseen, double since) const {
  for (const auto& [t, seen] : recent_views_) {
    if (unseen.empty()) return;
    if (t + 1e-9 < since) continue;
    carve(unseen, *seen, options_);
  }
}

EnvironmentUpdate ObstacleTracker::update(const FrameObstacles& frame) {
  EnvironmentUpdate up;
  up.timestamp = frame.timestamp;
  const double dt = started_ ? std::max(0.0, frame.timestamp - last_time_) : 0.0;
  // Time running backwards starts a new sequence: its views say nothing of this one's space.
  if (started_ && frame.timestamp < last_time_ - 1e-9) recent_views_.clear();
  started_ = true;
  last_time_ = frame.timestamp;
  if (options_.carve_views > 0 && !frame.seen.empty()) {
    recent_views_.emplace_back(frame.timestamp, std::make_shared<const SeenDepth>(frame.seen));
    while (static_cast<int>(recent_views_.size()) > options_.carve_views) {
      recent_views_.pop_front();
    }
  }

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
    t.history.push_back(sighting(frame.timestamp, det));
    if (t.history.size() > 15) t.history.erase(t.history.begin());
    t.velocity = fit_velocity(t.history);
    const bool moving = t.velocity.norm() > options_.moving_speed;
    if (moving || det.cloud.empty()) {
      grids_.erase(t.id);  // what moved is not fused: a static track starts afresh
      t.static_since = frame.timestamp;
      t.views = 0;
      t.fused = false;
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
      if (options_.fuse) {
        fuse_view(t, det.cloud, frame.X_WC.translation());
      } else {
        merge_cells(t.cloud, det.cloud, options_.max_points);
      }
      t.strip = det.strip;
      std::vector<Vector3d> fresh = det.unseen;
      carve_by_recent_views(fresh, t.static_since);
      if (options_.fuse && options_.carve_fused) {
        carve_by_fused_surface(fresh, t, frame.X_WC.translation());
      }
      if (options_.carve_unseen) {
        carve(t.unseen, frame.seen, options_, &frame.floor);
        merge_cells(t.unseen, fresh, options_.max_points);
      } else {
        t.unseen = std::move(fresh);
      }
      // The union of cells keeps every view's noise: the margin of the farthest. The fused
      // surface is the weighted mean of the views, no noisier than the newest (nearest) view
      // alone: its margin.
      t.range = t.fused ? det.range : std::max(t.range, det.range);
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
    if (options_.carve_unseen) merge_cells(t.unseen, {}, options_.max_points);
    if (options_.fuse && !det.cloud.empty()) fuse_view(t, det.cloud, frame.X_WC.translation());
    t.hits = 1;
    t.last_seen = frame.timestamp;
    t.static_since = frame.timestamp;
    t.history.push_back(sighting(frame.timestamp, det));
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
      // A miss only where the frame looked at the track's centre (in view, not behind
      // something nearer): a static obstacle out of view (the head turned away, or the image
      // border) is not gone. Without depths (no pose) every frame counts, and so does every
      // frame for a moving track, whose prediction would otherwise drift on for ever.
      const bool looked =
          moving || frame.seen.empty() ||
          frame.seen.sees(tr.box.center, options_.carve_margin, options_.fit.noise_sigma_per_z2);
      if (!near_feet && looked) ++tr.misses;
      if (tr.misses >= options_.remove_after) {
        if (tr.confirmed) up.removed.push_back(tr.id);
        grids_.erase(tr.id);
        continue;
      }
      if (moving && tr.confirmed) up.changed.push_back(tr);
      // A static track out of sight (or not detected) still loses what this frame saw past:
      // near an obstacle the head camera sees the floor behind it once the obstacle itself has
      // left the view.
      if (!moving && options_.carve_unseen && !tr.unseen.empty() && frame.floor.found) {
        if (carve(tr.unseen, frame.seen, options_, &frame.floor) > 0) {
          refit(tr, frame.floor, options_.fit);
          if (tr.confirmed) up.changed.push_back(tr);
        }
      }
    }
    kept.push_back(std::move(tr));
  }
  tracks_ = std::move(kept);
  return up;
}

}  // namespace hurdle::perception
