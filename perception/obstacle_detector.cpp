#include "perception/obstacle_detector.hpp"

#include "geometry/check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include <pcl/ModelCoefficients.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <opencv2/imgproc.hpp>

#include "perception/ssv_fit.hpp"

namespace hurdle::perception {
namespace {

using Eigen::Vector3d;

int find_root(std::vector<int>& parent, int i) {
  while (parent[static_cast<std::size_t>(i)] != i) {
    parent[static_cast<std::size_t>(i)] =
        parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    i = parent[static_cast<std::size_t>(i)];
  }
  return i;
}

void unite(std::vector<int>& parent, int a, int b) {
  a = find_root(parent, a);
  b = find_root(parent, b);
  if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
}

// A floor-fixed frame W for a camera without a pose: z along the floor normal (expressed in C),
// origin below the camera, x along the camera's view projected onto the floor.
Eigen::Isometry3d floor_frame(const FloorPlane& floor_C) {
  const Vector3d z = floor_C.normal;
  Vector3d x = Vector3d::UnitZ() - z * z.z();  // camera forward, projected
  if (x.norm() < 1e-6) x = Vector3d::UnitX() - z * z.x();
  x.normalize();
  const Vector3d y = z.cross(x);
  Eigen::Isometry3d X_CW = Eigen::Isometry3d::Identity();
  X_CW.linear().col(0) = x;
  X_CW.linear().col(1) = y;
  X_CW.linear().col(2) = z;
  X_CW.translation() = -z * floor_C.offset;  // the camera's foot point on the floor
  return X_CW.inverse();                     // X_WC
}

}  // namespace

void DetectorOptions::validate() const {
  auto check = [](const char* name, double v, double lo, double hi) {
    geometry::check_in_range("DetectorOptions", name, v, lo, hi);
  };
  check("stride", stride, 1, 64);
  check("max_range", max_range, 0.1, 1e3);
  check("floor_threshold", floor_threshold, 1e-4, 1.0);
  check("floor_iterations", floor_iterations, 1, 1e6);
  check("floor_max_tilt_deg", floor_max_tilt_deg, 0.0, 90.0);
  check("floor_min_inliers", floor_min_inliers, 3, 1e9);
  check("min_height", min_height, 0.0, 10.0);
  check("cluster_tolerance", cluster_tolerance, 1e-4, 10.0);
  check("min_points", min_points, 1, 1e9);
  check("min_obstacle_height", min_obstacle_height, 0.0, 10.0);
  check("margin", margin, 0.0, 1.0);
  check("floor_band", floor_band, 0.0, 10.0);
  check("noise_sigma_per_z2", noise_sigma_per_z2, 0.0, 1.0);
  check("max_ssvs", max_ssvs, 1, 3);
  check("dropout_reach", dropout_reach, 0, 1e4);
  check("unseen_max_length", unseen_max_length, 0.0, 1e3);
  check("dropout_near_slack", dropout_near_slack, 0.0, 1e3);
}

struct ObstacleDetector::Impl {
  DetectorOptions options;
  // Buffers reused across frames.
  std::vector<Vector3d> points;  // strided grid, in W
  std::vector<std::uint8_t> valid;
  std::vector<double> height;
  std::vector<int> parent;
  std::vector<std::uint8_t> under_cut;  // valid, but not above the floor cut
  std::vector<std::uint8_t> dropout;    // no depth at all (the sensor returned nothing)
  std::vector<int> strip_stamp;         // last cluster that took the pixel into its strip
  std::vector<int> dropout_stamp;       // last cluster that took the dropout pixel
  cv::Mat dropout_labels, dropout_stats, dropout_centroids;

  // Keeps only the dropouts that the image encloses: a region of missing depth that runs into
  // the image border may be the room beyond the sensor's range rather than a face the sensor
  // could not measure. Connected components (4-neighbours) of the grid, with OpenCV.
  void keep_enclosed_dropouts(int gw, int gh) {
    const cv::Mat mask(gh, gw, CV_8U, dropout.data());
    const int labels = cv::connectedComponentsWithStats(mask, dropout_labels, dropout_stats,
                                                        dropout_centroids, 4, CV_32S);
    for (int gv = 0; gv < gh; ++gv) {
      const int* row = dropout_labels.ptr<int>(gv);
      for (int gu = 0; gu < gw; ++gu) {
        const int l = row[gu];
        if (l <= 0 || l >= labels) continue;
        const int* st = dropout_stats.ptr<int>(l);
        const int x = st[cv::CC_STAT_LEFT], y = st[cv::CC_STAT_TOP];
        if (x == 0 || y == 0 || x + st[cv::CC_STAT_WIDTH] == gw || y + st[cv::CC_STAT_HEIGHT] == gh)
          dropout[static_cast<std::size_t>(gv) * gw + gu] = 0;
      }
    }
  }
  std::vector<std::pair<int, int>> stack;

  // The sensor's dropouts next to a cluster: grid pixels with no depth (a structured-light
  // sensor returns nothing from faces seen at grazing angles), reached from the cluster through
  // other dropouts in at most o.dropout_reach grid steps. What such a pixel's ray meets is
  // unknown, but if it is this obstacle, it is at most `top` above the floor: the ray's stretch
  // from where it descends below `top` (but no nearer than `z_near`) to where it meets the floor
  // is added, as points at most `spacing` apart. Rays that do not descend, or whose stretch is
  // longer than o.unseen_max_length, are left out (they look over the obstacle into the
  // distance).
  void add_dropouts(const std::vector<int>& cluster, int stamp, int gw, int gh, double top,
                    double z_near, double spacing, const FloorPlane& floor,
                    const Eigen::Isometry3d& X_WC, const datasets::Intrinsics& K,
                    const DetectorOptions& o, std::vector<Vector3d>& out) {
    const int n = gw * gh;
    const Vector3d camera = X_WC.translation();
    const double h_camera = floor.height(camera);
    // Breadth first (the stack used as a queue), so each dropout is reached in its fewest steps.
    stack.clear();
    for (int i : cluster) stack.emplace_back(i, 0);
    for (std::size_t head = 0; head < stack.size(); ++head) {
      const auto [i, steps] = stack[head];
      if (steps >= o.dropout_reach) continue;
      const int gu = i % gw;
      for (const int j : {gu + 1 < gw ? i + 1 : -1, gu > 0 ? i - 1 : -1, i + gw, i - gw}) {
        if (j < 0 || j >= n || !dropout[static_cast<std::size_t>(j)]) continue;
        if (dropout_stamp[static_cast<std::size_t>(j)] == stamp) continue;
        dropout_stamp[static_cast<std::size_t>(j)] = stamp;
        stack.emplace_back(j, steps + 1);
        // The ray p(z) = camera + z d, z the depth along the optical axis.
        const Vector3d d = X_WC.linear() *
                           datasets::back_project(K, (j % gw) * o.stride, (j / gw) * o.stride, 1.0);
        const double descent = -floor.normal.dot(d);  // height lost per metre of depth
        if (!(descent > 1e-6)) continue;
        const double z_floor = h_camera / descent;
        const double z_top = std::max(z_near, (h_camera - top) / descent);
        const double length = (z_floor - z_top) * d.norm();
        if (!(length > 0.0) || length > o.unseen_max_length || z_floor > o.max_range) continue;
        const int pieces = std::max(1, static_cast<int>(std::ceil(length / spacing)));
        for (int k = 0; k <= pieces; ++k) {
          out.push_back(camera + d * (z_top + (z_floor - z_top) * k / pieces));
        }
      }
    }
  }

  // The strip that the floor cut removed at a cluster's foot: from each of the cluster's
  // lowest points, walk through neighbouring under-cut pixels while the surface keeps
  // descending (each step lower by at least kDescent, still above the floor, and as close as
  // cluster neighbours are) for at most kSteps grid steps. The floor itself does not descend,
  // so it stops the walk; floor noise lets it go a pixel or two at most. Each walked pixel is
  // added with its foot, and so is its step extended down to the floor (at most one more step):
  // where the walk ends, the surface meets the floor between that pixel and the next; earlier
  // on the walk, the extension lies under the surface, inside the obstacle.
  // The shadows of the side contours: a cluster pixel whose left or right neighbour is the floor
  // or lies farther by more than `step` is on the obstacle's side contour, and behind it the
  // camera may be looking along a face edge-on that no pixel samples (a face at 89 degrees
  // shows as a fraction of a pixel). Its ray's stretch from the pixel back to the floor is
  // added, as points at most `step` apart, unless longer than o.unseen_max_length.
  void add_side_shadows(const std::vector<int>& cluster, int gw, double step,
                        const FloorPlane& floor, const Vector3d& camera, const DetectorOptions& o,
                        std::vector<Vector3d>& out) const {
    const double h_camera = floor.height(camera);
    for (int i : cluster) {
      const int gu = i % gw;
      const Vector3d& p = points[static_cast<std::size_t>(i)];
      const double range = (p - camera).norm();
      bool contour = false;
      for (const int j : {gu + 1 < gw ? i + 1 : -1, gu > 0 ? i - 1 : -1}) {
        if (j < 0) continue;
        const auto k = static_cast<std::size_t>(j);
        contour =
            contour || under_cut[k] || (valid[k] && (points[k] - camera).norm() > range + step);
      }
      if (!contour) continue;
      const Vector3d d = p - camera;  // the ray: camera + s d, p at s = 1
      const double descent = -floor.normal.dot(d);
      if (!(descent > 1e-9)) continue;
      const double s_floor = h_camera / descent;
      const double length = (s_floor - 1.0) * range;
      if (!(length > 0.0) || length > o.unseen_max_length) continue;
      const int pieces = std::max(1, static_cast<int>(std::ceil(length / step)));
      for (int k = 1; k <= pieces; ++k)
        out.push_back(camera + d * (1.0 + (s_floor - 1.0) * k / pieces));
    }
  }

  void add_strip(const std::vector<int>& cluster, int stamp, int gw, int gh, double band,
                 const FloorPlane& floor, const Vector3d& camera, const DetectorOptions& o,
                 std::vector<Vector3d>& out) {
    constexpr double kDescent = 5e-4;  // [m] per grid step
    constexpr int kSteps = 16;
    const int n = gw * gh;
    for (int i0 : cluster) {
      if (height[static_cast<std::size_t>(i0)] >= band) continue;
      stack.clear();
      stack.emplace_back(i0, 0);
      while (!stack.empty()) {
        const auto [i, steps] = stack.back();
        stack.pop_back();
        const Vector3d& p = points[static_cast<std::size_t>(i)];
        const double h = height[static_cast<std::size_t>(i)];
        const double tol = o.cluster_tolerance + 0.02 * (p - camera).norm();
        const int gu = i % gw;
        for (const int j : {gu + 1 < gw ? i + 1 : -1, gu > 0 ? i - 1 : -1, i + gw, i - gw}) {
          if (j < 0 || j >= n || !under_cut[static_cast<std::size_t>(j)]) continue;
          const double hj = height[static_cast<std::size_t>(j)];
          const Vector3d& q = points[static_cast<std::size_t>(j)];
          if (!(hj > 0.0) || hj > h - kDescent || (q - p).squaredNorm() >= tol * tol) continue;
          if (strip_stamp[static_cast<std::size_t>(j)] == stamp) continue;
          strip_stamp[static_cast<std::size_t>(j)] = stamp;
          out.push_back(q);
          out.push_back(q - floor.normal * hj);
          if (steps + 1 < kSteps) stack.emplace_back(j, steps + 1);
          // The walk's end below q: q + (q - p) s reaches the floor at s = hj / (h - hj).
          const double s = std::min(1.0, hj / (h - hj));
          const Vector3d end = q + (q - p) * s;
          out.push_back(end - floor.normal * floor.height(end));
        }
      }
    }
  }
  pcl::PointCloud<pcl::PointXYZ>::Ptr sample{new pcl::PointCloud<pcl::PointXYZ>};

  // RANSAC over every 2nd valid grid point; a known pose constrains the normal near +z.
  FloorPlane find_floor(bool constrain_to_z, const Vector3d& camera) {
    sample->clear();
    for (std::size_t i = 0; i < points.size(); i += 2) {
      if (valid[i])
        sample->push_back(pcl::PointXYZ(static_cast<float>(points[i].x()),
                                        static_cast<float>(points[i].y()),
                                        static_cast<float>(points[i].z())));
    }
    FloorPlane floor;
    if (static_cast<int>(sample->size()) < options.floor_min_inliers) return floor;
    pcl::SACSegmentation<pcl::PointXYZ> seg;
    seg.setOptimizeCoefficients(true);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setDistanceThreshold(options.floor_threshold);
    seg.setMaxIterations(options.floor_iterations);
    if (constrain_to_z) {
      seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
      seg.setAxis(Eigen::Vector3f::UnitZ());
      seg.setEpsAngle(options.floor_max_tilt_deg * M_PI / 180.0);
    } else {
      seg.setModelType(pcl::SACMODEL_PLANE);
    }
    seg.setInputCloud(sample);
    pcl::PointIndices inliers;
    pcl::ModelCoefficients coefficients;
    seg.segment(inliers, coefficients);
    if (coefficients.values.size() != 4 ||
        static_cast<int>(inliers.indices.size()) < options.floor_min_inliers) {
      return floor;
    }
    Vector3d n(coefficients.values[0], coefficients.values[1], coefficients.values[2]);
    double d = coefficients.values[3];
    const double len = n.norm();
    if (!(len > 0.0) || !std::isfinite(d)) return floor;
    n /= len;
    d /= len;
    if (n.dot(camera) + d < 0.0) {  // the camera is above the floor: make n point to it
      n = -n;
      d = -d;
    }
    floor.normal = n;
    floor.offset = d;
    floor.inliers = static_cast<int>(inliers.indices.size());
    floor.found = true;
    return floor;
  }
};

ObstacleDetector::ObstacleDetector(const DetectorOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.validate();
  impl_->options = options;
}
ObstacleDetector::~ObstacleDetector() = default;
ObstacleDetector::ObstacleDetector(ObstacleDetector&&) noexcept = default;
ObstacleDetector& ObstacleDetector::operator=(ObstacleDetector&&) noexcept = default;

FrameObstacles ObstacleDetector::detect(const datasets::Frame& frame) {
  Impl& im = *impl_;
  const DetectorOptions& o = im.options;
  const datasets::Intrinsics& K = frame.intrinsics;
  frame.validate("ObstacleDetector");
  FrameObstacles out;
  out.timestamp = frame.timestamp;
  out.pose_known = frame.X_WC.has_value();

  // The strided grid in the camera frame; non-finite, non-positive and far depths are invalid.
  const int gw = (K.width + o.stride - 1) / o.stride, gh = (K.height + o.stride - 1) / o.stride;
  const std::size_t n = static_cast<std::size_t>(gw) * gh;
  im.points.resize(n);
  im.valid.assign(n, 0);
  im.dropout.assign(n, 0);
  im.height.assign(n, 0.0);
  for (int gv = 0; gv < gh; ++gv) {
    for (int gu = 0; gu < gw; ++gu) {
      const int u = gu * o.stride, v = gv * o.stride;
      const float z = frame.depth.at(u, v);
      const std::size_t i = static_cast<std::size_t>(gv) * gw + gu;
      if (!(z > 0.0f) || !std::isfinite(z)) {
        im.dropout[i] = 1;
        continue;
      }
      if (z > o.max_range) continue;
      im.points[i] = datasets::back_project(K, u, v, z);
      im.valid[i] = 1;
      ++out.valid_points;
    }
  }
  if (out.valid_points == 0) {
    out.note = "no valid depth in the frame";
    return out;
  }
  if (o.dropout_reach > 0) im.keep_enclosed_dropouts(gw, gh);
  // Into W where the pose is known; else find the floor in C and derive W from it.
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  if (out.pose_known) {
    X_WC = *frame.X_WC;
    for (std::size_t i = 0; i < n; ++i) {
      if (im.valid[i]) im.points[i] = X_WC * im.points[i];
    }
    out.floor = im.find_floor(true, X_WC.translation());
    if (!out.floor.found) out.note = "no floor found: z = 0 of the pose assumed";
  } else {
    const FloorPlane floor_C = im.find_floor(false, Vector3d::Zero());
    if (floor_C.found) {
      X_WC = floor_frame(floor_C);
      for (std::size_t i = 0; i < n; ++i) {
        if (im.valid[i]) im.points[i] = X_WC * im.points[i];
      }
      out.floor = floor_C;
      out.floor.normal = Vector3d::UnitZ();
      out.floor.offset = 0.0;
    } else {
      out.note = "no pose and no floor: results in the camera frame, heights along -y";
      out.floor.normal = -Vector3d::UnitY();
      out.floor.offset = -1e9;  // every point counts as above the floor
    }
  }
  out.X_WC = X_WC;

  // Obstacle points: valid and above the floor. Valid points under the cut are remembered: the
  // strip at an obstacle's foot is among them.
  im.under_cut.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!im.valid[i]) continue;
    im.height[i] = out.floor.height(im.points[i]);
    if (im.height[i] <= o.min_height) {
      im.valid[i] = 0;
      im.under_cut[i] = 1;
    }
  }
  // Organized connected components: 4-neighbours on the grid join when closer than the
  // tolerance, which grows with depth (noise and pixel footprint).
  im.parent.resize(n);
  std::iota(im.parent.begin(), im.parent.end(), 0);
  const Vector3d camera = X_WC.translation();
  for (int gv = 0; gv < gh; ++gv) {
    for (int gu = 0; gu < gw; ++gu) {
      const int i = gv * gw + gu;
      if (!im.valid[static_cast<std::size_t>(i)]) continue;
      const Vector3d& p = im.points[static_cast<std::size_t>(i)];
      const double tol = o.cluster_tolerance + 0.02 * (p - camera).norm();
      for (const int j : {gu + 1 < gw ? i + 1 : -1, gv + 1 < gh ? i + gw : -1}) {
        if (j < 0 || !im.valid[static_cast<std::size_t>(j)]) continue;
        if ((im.points[static_cast<std::size_t>(j)] - p).squaredNorm() < tol * tol)
          unite(im.parent, i, j);
      }
    }
  }
  std::vector<std::vector<int>> clusters;
  std::vector<int> cluster_of(n, -1);
  for (int i = 0; i < static_cast<int>(n); ++i) {
    if (!im.valid[static_cast<std::size_t>(i)]) continue;
    const int r = find_root(im.parent, i);
    if (cluster_of[static_cast<std::size_t>(r)] < 0) {
      cluster_of[static_cast<std::size_t>(r)] = static_cast<int>(clusters.size());
      clusters.emplace_back();
    }
    clusters[static_cast<std::size_t>(cluster_of[static_cast<std::size_t>(r)])].push_back(i);
  }

  // Fit each cluster that matters, down to the floor.
  std::vector<Vector3d> fit_points, strip, unseen;
  std::vector<geometry::Ssv> box_ssvs;
  im.strip_stamp.assign(n, -1);
  im.dropout_stamp.assign(n, -1);
  int stamp = -1;
  for (const auto& c : clusters) {
    if (static_cast<int>(c.size()) < o.min_points) continue;
    double top = 0.0;
    for (int i : c) top = std::max(top, im.height[static_cast<std::size_t>(i)]);
    if (top < o.min_obstacle_height) continue;
    // Down to the floor: the points of the lowest band (within floor_band of the cut at
    // min_height) are also taken at their foot on the floor, which restores the strip of the
    // obstacle that the floor cut removed without adding the shadow of overhanging parts.
    fit_points.clear();
    const double band = o.min_height + o.floor_band;
    const bool have_floor = out.floor.offset > -1e8;
    for (int i : c) {
      const Vector3d& p = im.points[static_cast<std::size_t>(i)];
      const double h = im.height[static_cast<std::size_t>(i)];
      fit_points.push_back(p);
      if (have_floor && h < band) fit_points.push_back(p - out.floor.normal * h);
    }
    strip.clear();
    double far = 0.0;
    for (int i : c) far = std::max(far, (im.points[static_cast<std::size_t>(i)] - camera).norm());
    // Sets of SSVs: the parts of a split share the points as far apart as cluster neighbours.
    const double overlap = o.cluster_tolerance + 0.02 * far;
    ++stamp;
    if (have_floor) im.add_strip(c, stamp, gw, gh, band, out.floor, camera, o, strip);
    unseen.clear();
    if (have_floor && o.dropout_reach > 0) {
      // The stretch starts no nearer than the cluster's nearest point, less a slack.
      const Eigen::Isometry3d X_CW = X_WC.inverse();
      double z_near = std::numeric_limits<double>::infinity();
      for (int i : c)
        z_near = std::min(z_near, (X_CW * im.points[static_cast<std::size_t>(i)]).z());
      z_near = std::max(0.0, z_near - o.dropout_near_slack);
      im.add_dropouts(c, stamp, gw, gh, top, z_near, overlap, out.floor, X_WC, K, o, unseen);
    }
    if (have_floor && o.shadow_side_contours) {
      im.add_side_shadows(c, gw, overlap, out.floor, camera, o, unseen);
    }
    fit_points.insert(fit_points.end(), strip.begin(), strip.end());
    const std::size_t measured = fit_points.size();
    fit_points.insert(fit_points.end(), unseen.begin(), unseen.end());
    // Noise margin: the fixed one, or three sigma of the depth noise at the cluster's farthest
    // point, whichever is larger.
    const double margin = std::max(o.margin, 3.0 * o.noise_sigma_per_z2 * far * far);
    const SsvFit fit = fit_ssvs(fit_points, margin, o.max_ssvs, overlap);
    DetectedObstacle ob;
    ob.points = static_cast<int>(c.size());
    ob.ssvs = fit.best().ssvs;
    ob.kind = fit.best().kind;
    ob.volume = fit.best().volume;
    // The box of the points themselves (tight: the obstacle's height, width, depth and yaw).
    box_ssvs.clear();
    for (std::size_t k = 0; k < measured; ++k) {
      box_ssvs.push_back(geometry::Ssv::point(fit_points[k], 0.0));
    }
    ob.box = geometry::gravity_aligned_box(box_ssvs);
    if (o.keep_clouds) {
      for (int i : c) ob.cloud.push_back(im.points[static_cast<std::size_t>(i)]);
      ob.strip = strip;
      ob.unseen = unseen;
    }
    out.obstacles.push_back(std::move(ob));
  }
  if (out.obstacles.empty() && out.note.empty()) out.note = "no obstacle above the floor";
  return out;
}

}  // namespace hurdle::perception
