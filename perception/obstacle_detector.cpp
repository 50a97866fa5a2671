#include "perception/obstacle_detector.hpp"

#include "geometry/check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <unordered_set>

#include <Eigen/Eigenvalues>

#include <pcl/ModelCoefficients.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <opencv2/imgproc.hpp>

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
  check("mixed_pixel_jump", mixed_pixel_jump, 0.0, 10.0);
  check("max_fit_points", max_fit_points, 100, 1e8);
  check("fit_cell", fit_cell, 1e-4, 1.0);
  check("shadow_baselines.size()", static_cast<double>(shadow_baselines.size()), 0, 4);
  for (const double b : shadow_baselines) check("shadow_baselines[]", b, -1.0, 1.0);
}

FitOptions DetectorOptions::fit_options() const {
  FitOptions f;
  f.margin = margin;
  f.noise_sigma_per_z2 = noise_sigma_per_z2;
  f.foot_band = min_height + floor_band;
  f.cluster_tolerance = cluster_tolerance;
  f.max_ssvs = max_ssvs;
  f.slab = slab;
  return f;
}

struct ObstacleDetector::Impl {
  DetectorOptions options;
  FitOptions fit_options;                      // options.fit_options()
  int gw = 0, gh = 0;                          // the strided grid of the current frame
  std::vector<Vector3d> cloud, strip, unseen;  // of the current cluster
  // The current cluster's reduction to cells (max_fit_points), if it had more points.
  int reduced_from = 0, reduced_points = 0;
  double reduced_cell = 0.0;

  int sample_grid(const datasets::Frame& frame);
  void keep_seen_depth(const datasets::Frame& frame, SeenDepth& seen) const;
  int drop_mixed_pixels();
  std::vector<std::uint8_t> mixed;  // grid points dropped as mixed pixels
  void place_in_world(const datasets::Frame& frame, FrameObstacles& out);
  std::vector<std::vector<int>> cluster(const FloorPlane& floor, const Vector3d& camera);
  bool fit_cluster(const std::vector<int>& c, int stamp, const FrameObstacles& frame,
                   const datasets::Intrinsics& K, DetectedObstacle& ob);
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

  // The views of a cluster from the viewpoints a depth pixel needs besides the camera's own: a
  // structured-light projector beside the camera along its x axis (Kinect: 7.5 cm; Khoshelham
  // and Elberink 2012), and for depth registered to a colour camera also the depth camera.
  // Camera and viewpoint share rows, and a point at pixel column u and optical depth z lies at
  // the viewpoint's column u - fx b / z. Per grid row, the nearest cluster depth over each
  // column of the view the cluster covers: each cluster pixel covers its own column, and
  // neighbouring cluster pixels in a row the columns between them (the surface between them).
  struct ShadowView {
    double fb = 0.0;  // fx * baseline [px m]
    int row0 = 0, rows = 0, col0 = 0, cols = 0;
    std::vector<float> depth;  // rows x cols: the nearest cluster depth over each column
  };
  std::vector<ShadowView> shadow_views;  // one per DetectorOptions::shadow_baselines
  std::vector<int> cluster_stamp;        // last cluster that holds the grid pixel

  void build_shadow_views(const std::vector<int>& cluster, int stamp, int gw,
                          const Eigen::Isometry3d& X_WC, const datasets::Intrinsics& K,
                          const DetectorOptions& o) {
    shadow_views.resize(o.shadow_baselines.size());
    if (cluster.empty()) return;
    for (int i : cluster) cluster_stamp[static_cast<std::size_t>(i)] = stamp;
    const Eigen::Isometry3d X_CW = X_WC.inverse();
    cluster_depth.resize(cluster.size());
    for (std::size_t k = 0; k < cluster.size(); ++k)
      cluster_depth[k] = (X_CW * points[static_cast<std::size_t>(cluster[k])]).z();
    for (std::size_t b = 0; b < o.shadow_baselines.size(); ++b)
      build_shadow_view(cluster, stamp, gw, K.fx * o.shadow_baselines[b], o, shadow_views[b]);
    // A zero baseline is the camera itself, from which no dropout ray is hidden.
  }

  void build_shadow_view(const std::vector<int>& cluster, int stamp, int gw, double fb,
                         const DetectorOptions& o, ShadowView& view) const {
    view.fb = fb;
    int r0 = std::numeric_limits<int>::max(), r1 = -1;
    double c0 = std::numeric_limits<double>::infinity(), c1 = -c0;
    auto column = [&](int i, double z) { return (i % gw) * o.stride - fb / z; };
    for (std::size_t k = 0; k < cluster.size(); ++k) {
      const int i = cluster[k];
      r0 = std::min(r0, i / gw);
      r1 = std::max(r1, i / gw);
      c0 = std::min(c0, column(i, cluster_depth[k]));
      c1 = std::max(c1, column(i, cluster_depth[k]));
    }
    // A point almost at the camera shifts by f b / z without bound: keep the view within a
    // grid width either side of the image (found by fuzzing: -inf converted to int).
    const double span = static_cast<double>(gw) * o.stride;
    c0 = std::clamp(c0, -span, 2.0 * span);
    c1 = std::clamp(c1, -span, 2.0 * span);
    view.row0 = r0;
    view.rows = r1 - r0 + 1;
    view.col0 = static_cast<int>(std::floor(c0)) - 1;
    view.cols = static_cast<int>(std::ceil(c1)) + 2 - view.col0;
    view.depth.assign(static_cast<std::size_t>(view.rows) * view.cols,
                      std::numeric_limits<float>::infinity());
    auto cover = [&](int row, double a, double b, double z) {
      if (a > b) std::swap(a, b);
      const int from = std::max(0, static_cast<int>(std::lround(a)) - view.col0);
      const int to = std::min(view.cols - 1, static_cast<int>(std::lround(b)) - view.col0);
      float* line = view.depth.data() + static_cast<std::size_t>(row - view.row0) * view.cols;
      for (int c = from; c <= to; ++c) line[c] = std::min(line[c], static_cast<float>(z));
    };
    // Cluster pixels are sorted by grid index, so a right neighbour in the cluster is the next.
    for (std::size_t k = 0; k < cluster.size(); ++k) {
      const int i = cluster[k];
      const double z = cluster_depth[k];
      const double ci = column(i, z);
      cover(i / gw, ci, ci, z);
      if (k + 1 < cluster.size() && cluster[k + 1] == i + 1 && (i % gw) + 1 < gw &&
          cluster_stamp[static_cast<std::size_t>(i + 1)] == stamp) {
        const double zj = cluster_depth[k + 1];
        cover(i / gw, ci, column(i + 1, zj), std::max(z, zj));
      }
    }
  }
  std::vector<double> cluster_depth;  // optical depth of each cluster pixel

  // True if the point at optical depth z on grid pixel j's ray is hidden by the cluster from one
  // of the viewpoints the sensor needs (build_shadow_views): a cluster point at least 1 cm
  // nearer covers its column in that view.
  bool in_shadow(int j, double z, int gw, int stride) const {
    if (!(z > 0.0)) return false;
    constexpr double kNearer = 0.01;  // [m]
    for (const ShadowView& v : shadow_views) {
      const int row = j / gw - v.row0;
      if (row < 0 || row >= v.rows) continue;
      const int c = static_cast<int>(std::lround((j % gw) * stride - v.fb / z)) - v.col0;
      if (c < 0 || c >= v.cols) continue;
      if (v.depth[static_cast<std::size_t>(row) * v.cols + c] < z - kNearer) return true;
    }
    return false;
  }

  // The sensor's dropouts next to a cluster: grid pixels with no depth (a structured-light
  // sensor returns nothing from faces seen at grazing angles), reached from the cluster through
  // other dropouts in at most o.dropout_reach grid steps. What such a pixel's ray meets is
  // unknown, but if it is this obstacle, it is at most `top` above the floor: the ray's stretch
  // from where it descends below `top` (but no nearer than `r_near` along the floor) to where
  // it is min_height above the floor is added, as points at most `spacing` apart. Rays that do
  // not descend, or whose stretch to the floor is longer than o.unseen_max_length, are left out
  // (they look over the obstacle into the distance).
  void add_dropouts(const std::vector<int>& cluster, int stamp, int gw, int gh, double top,
                    double r_near, double spacing, const FloorPlane& floor,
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
        const double along_floor = (d + descent * floor.normal).norm();  // per metre of depth
        const double z_near = along_floor > 1e-9 ? r_near / along_floor : 0.0;
        const double z_top = std::max(z_near, (h_camera - top) / descent);
        const double length = (z_floor - z_top) * d.norm();
        if (!(length > 0.0) || length > o.unseen_max_length || z_floor > o.max_range) continue;
        // Where the ray meets the floor, the sensor would measure it unless something nearer
        // is in the way or the projector does not light it: hidden from the projector (or
        // another viewpoint the sensor needs) by the cluster, the dropout is the cluster's
        // shadow and the ray is not filled.
        if (in_shadow(j, z_floor, gw, o.stride)) continue;
        // Down to the floor cut: lower is floor to the detector, as for measured points (a
        // view from afar otherwise leaves points on the floor far behind the obstacle, which
        // no later view can see past).
        const double z_low = (h_camera - o.min_height) / descent;
        if (!(z_low > z_top)) continue;
        const double low_length = (z_low - z_top) * d.norm();
        const int pieces = std::max(1, static_cast<int>(std::ceil(low_length / spacing)));
        for (int k = 0; k <= pieces; ++k) {
          out.push_back(camera + d * (z_top + (z_low - z_top) * k / pieces));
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

  // RANSAC over every 2nd valid grid point; a known pose constrains the normal near +z. With
  // DetectorOptions::refine_floor, RANSAC's hypotheses are scored on at most kRansacPoints of
  // the valid grid points (every k-th) and the plane it finds is then refined on every 2nd
  // valid grid point: least squares (the points' principal plane) on those within the inlier
  // distance, again on the new plane's inliers, until the plane settles. PCL's one refinement on
  // the best hypothesis' inliers leaves the plane where that hypothesis' band cut the noise (on
  // the Kinect model's exp1 frames up to 5 mm off and 0.23 degrees tilted, rising with
  // distance); the refinement run to its fixed point does not depend on which hypothesis won.
  static constexpr std::size_t kRansacPoints = 8192;
  FloorPlane find_floor(bool constrain_to_z, const Vector3d& camera) {
    const bool refine = options.refine_floor;
    std::size_t valid_count = 0;  // only the refinement's sample needs it
    if (refine) {
      for (std::size_t i = 0; i < points.size(); ++i) valid_count += valid[i] != 0;
    }
    FloorPlane floor;
    const std::size_t step =
        refine ? std::max<std::size_t>(1, valid_count / kRansacPoints) : std::size_t{1};
    sample->clear();
    for (std::size_t i = 0, k = 0; i < points.size(); ++i) {
      if (!refine && i % 2 != 0) continue;
      if (!valid[i] || k++ % step != 0) continue;
      sample->push_back(pcl::PointXYZ(static_cast<float>(points[i].x()),
                                      static_cast<float>(points[i].y()),
                                      static_cast<float>(points[i].z())));
    }
    if (static_cast<int>(refine ? valid_count / 2 : sample->size()) < options.floor_min_inliers) {
      return floor;
    }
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
    // Scored on every step-th valid point: the least inliers scale alike.
    const int min_sample_inliers =
        refine ? static_cast<int>(
                     std::ceil(2.0 * options.floor_min_inliers / static_cast<double>(step)))
               : options.floor_min_inliers;
    if (coefficients.values.size() != 4 ||
        static_cast<int>(inliers.indices.size()) < min_sample_inliers) {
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
    int count = static_cast<int>(inliers.indices.size());
    if (refine) {
      count = refine_floor(n, d, constrain_to_z);  // keeps n's side
      if (count < options.floor_min_inliers) return floor;
    }
    floor.normal = n;
    floor.offset = d;
    floor.inliers = count;
    floor.found = true;
    return floor;
  }

  // The fixed point of least squares on the inliers (see find_floor), on every 2nd valid grid
  // point; n, d in and out. Ends when the plane moves less than kRefineTolerance (its offset,
  // and its normal in radians) or after kRefineRounds fits; a refined normal that leaves the
  // known pose's tilt bound, or a degenerate inlier set, ends it at the last plane. Returns the
  // inliers (among the valid grid points used) of the plane the last fit was made on.
  static constexpr int kRefineRounds = 8;
  static constexpr double kRefineTolerance = 1e-4;
  int refine_floor(Vector3d& n, double& d, bool constrain_to_z) const {
    const double threshold = options.floor_threshold;
    const double max_tilt = options.floor_max_tilt_deg * M_PI / 180.0;
    int count = 0;
    for (int round = 0; round < kRefineRounds; ++round) {
      // Centred on the first inlier, to keep the sums' cancellation small far from the origin.
      Vector3d origin = Vector3d::Zero(), sum = Vector3d::Zero();
      Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
      std::size_t m = 0, k = 0;
      for (std::size_t i = 0; i < points.size(); ++i) {
        if (!valid[i] || k++ % 2 != 0 || std::abs(n.dot(points[i]) + d) > threshold) continue;
        if (m == 0) origin = points[i];
        const Vector3d q = points[i] - origin;
        sum += q;
        second.noalias() += q * q.transpose();
        ++m;
      }
      count = static_cast<int>(m);
      if (m < 3) break;
      const Vector3d mean = sum / static_cast<double>(m);
      const Eigen::Matrix3d cov = second / static_cast<double>(m) - mean * mean.transpose();
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
      if (eig.info() != Eigen::Success || !(eig.eigenvalues()(1) > 0.0)) break;
      Vector3d normal = eig.eigenvectors().col(0);  // the least eigenvalue's
      if (!normal.allFinite()) break;
      if (normal.dot(n) < 0.0) normal = -normal;
      if (constrain_to_z && std::acos(std::min(1.0, std::abs(normal.z()))) > max_tilt) break;
      const double offset = -normal.dot(origin + mean);
      const bool settled =
          (normal - n).norm() < kRefineTolerance && std::abs(offset - d) < kRefineTolerance;
      n = normal;
      d = offset;
      if (settled) break;
    }
    return count;
  }
};

ObstacleDetector::ObstacleDetector(const DetectorOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.validate();
  impl_->options = options;
  impl_->fit_options = options.fit_options();
  impl_->fit_options.validate();
}
ObstacleDetector::~ObstacleDetector() = default;
ObstacleDetector::ObstacleDetector(ObstacleDetector&&) noexcept = default;
ObstacleDetector& ObstacleDetector::operator=(ObstacleDetector&&) noexcept = default;

// The grid's measured depths (still in the camera frame) for carving free space.
void ObstacleDetector::Impl::keep_seen_depth(const datasets::Frame& frame, SeenDepth& seen) const {
  const datasets::Intrinsics& K = frame.intrinsics;
  const double s = options.stride;
  seen.X_CW = frame.X_WC->inverse();
  seen.width = gw;
  seen.height = gh;
  seen.fx = K.fx / s;
  seen.fy = K.fy / s;
  seen.cx = K.cx / s;
  seen.cy = K.cy / s;
  seen.z.assign(points.size(), 0.0f);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (valid[i]) seen.z[i] = static_cast<float>(points[i].z());
  }
}

namespace {

// Whether test(zm, z_p, gu, gv) holds at each of the 2 x 2 grid pixels (gu, gv) around p's
// projection, zm the depth measured there and z_p p's own; false where p does not project
// inside the grid (or lies behind the camera) or the frame has no depths.
template <class Test>
bool around_projection(const SeenDepth& s, const Vector3d& p_W, Test test) {
  if (s.z.empty()) return false;
  const Vector3d p = s.X_CW * p_W;
  if (!(p.z() > 1e-3)) return false;
  const double u = s.fx * p.x() / p.z() + s.cx, v = s.fy * p.y() / p.z() + s.cy;
  if (!(u >= 0.0 && v >= 0.0 && u < s.width - 1.0 && v < s.height - 1.0)) return false;
  const int gu = static_cast<int>(u), gv = static_cast<int>(v);
  for (int dv = 0; dv <= 1; ++dv) {
    for (int du = 0; du <= 1; ++du) {
      const double zm = s.z[static_cast<std::size_t>(gv + dv) * s.width + (gu + du)];
      if (!test(zm, p.z(), gu + du, gv + dv)) return false;
    }
  }
  return true;
}

}  // namespace

bool SeenDepth::sees_past(const Vector3d& p_W, double min_margin, double noise_sigma_per_z2) const {
  return around_projection(*this, p_W, [&](double zm, double z_p, int, int) {
    const double margin = std::max(min_margin, 3.0 * noise_sigma_per_z2 * zm * zm);
    return zm > z_p + margin;
  });
}

bool SeenDepth::sees_floor_past(const Vector3d& p_W, const FloorPlane& floor, double floor_band,
                                double noise_sigma_per_z2) const {
  if (!floor.found) return false;
  const double h_p = floor.height(p_W);
  const Eigen::Isometry3d X_WC = X_CW.inverse();
  return around_projection(*this, p_W, [&](double zm, double z_p, int gu, int gv) {
    if (!(zm > z_p)) return false;  // nothing measured, or nearer than p
    const Vector3d q_C((gu - cx) / fx * zm, (gv - cy) / fy * zm, zm);
    const double h_q = floor.height(X_WC * q_C);
    const double sigma = noise_sigma_per_z2 * zm * zm;
    return h_q < floor_band && h_q < h_p - std::max(0.005, 3.0 * sigma);
  });
}

bool SeenDepth::sees(const Vector3d& p_W, double min_margin, double noise_sigma_per_z2) const {
  return around_projection(*this, p_W, [&](double zm, double z_p, int, int) {
    const double margin = std::max(min_margin, 3.0 * noise_sigma_per_z2 * zm * zm);
    return zm > 0.0 && zm >= z_p - margin;
  });
}

// Stage 1: the strided grid in the camera frame; non-finite, non-positive and far depths are
// invalid, and pixels without any depth are the sensor's dropouts.
int ObstacleDetector::Impl::sample_grid(const datasets::Frame& frame) {
  const DetectorOptions& o = options;
  const datasets::Intrinsics& K = frame.intrinsics;
  gw = (K.width + o.stride - 1) / o.stride;
  gh = (K.height + o.stride - 1) / o.stride;
  const std::size_t n = static_cast<std::size_t>(gw) * gh;
  points.resize(n);
  valid.assign(n, 0);
  dropout.assign(n, 0);
  height.assign(n, 0.0);
  int count = 0;
  for (int gv = 0; gv < gh; ++gv) {
    for (int gu = 0; gu < gw; ++gu) {
      const int u = gu * o.stride, v = gv * o.stride;
      const float z = frame.depth.at(u, v);
      const std::size_t i = static_cast<std::size_t>(gv) * gw + gu;
      if (!(z > 0.0f) || !std::isfinite(z)) {
        dropout[i] = 1;
        continue;
      }
      if (z > o.max_range) continue;
      points[i] = datasets::back_project(K, u, v, z);
      valid[i] = 1;
      ++count;
    }
  }
  if (o.mixed_pixel_jump > 0.0) count -= drop_mixed_pixels();
  return count;
}

// Mixed ("flying") pixels: at a depth jump a sensor returns depths between the near and the far
// surface, points floating behind an obstacle's edges that are neither. A grid point whose two
// opposite neighbours (left and right, or above and below) are one nearer and one farther, each
// by more than mixed_pixel_jump of its depth (and the fixed cluster tolerance), is such a blend
// and is dropped (invalid, but not a dropout). A face seen obliquely steps through its pixels in
// depth too, but by less: 7.6 mm apart at 2 m with stride 2, a face at 75 degrees of incidence
// (where the sensor stops returning depth) steps by 2.8 cm.
int ObstacleDetector::Impl::drop_mixed_pixels() {
  const DetectorOptions& o = options;
  mixed.assign(points.size(), 0);
  auto z_at = [&](int i) { return points[static_cast<std::size_t>(i)].z(); };
  for (int gv = 1; gv + 1 < gh; ++gv) {
    for (int gu = 1; gu + 1 < gw; ++gu) {
      const int i = gv * gw + gu;
      if (!valid[static_cast<std::size_t>(i)]) continue;
      const double z = z_at(i);
      const double jump = std::max(o.cluster_tolerance, o.mixed_pixel_jump * z);
      for (const int step : {1, gw}) {
        const int a = i - step, b = i + step;
        if (!valid[static_cast<std::size_t>(a)] || !valid[static_cast<std::size_t>(b)]) continue;
        const double za = z_at(a), zb = z_at(b);
        if ((za < z - jump && zb > z + jump) || (zb < z - jump && za > z + jump)) {
          mixed[static_cast<std::size_t>(i)] = 1;
          break;
        }
      }
    }
  }
  int dropped = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!mixed[i]) continue;
    valid[i] = 0;
    ++dropped;
  }
  return dropped;
}

// Stage 2: into W where the pose is known (and the floor found there); else the floor found in
// C defines W. Sets out.floor, out.X_WC and a note where something is missing.
void ObstacleDetector::Impl::place_in_world(const datasets::Frame& frame, FrameObstacles& out) {
  const std::size_t n = points.size();
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  if (out.pose_known) {
    X_WC = *frame.X_WC;
    for (std::size_t i = 0; i < n; ++i) {
      if (valid[i]) points[i] = X_WC * points[i];
    }
    out.floor = find_floor(true, X_WC.translation());
    if (!out.floor.found) out.note = "no floor found: z = 0 of the pose assumed";
  } else {
    const FloorPlane floor_C = find_floor(false, Vector3d::Zero());
    if (floor_C.found) {
      X_WC = floor_frame(floor_C);
      for (std::size_t i = 0; i < n; ++i) {
        if (valid[i]) points[i] = X_WC * points[i];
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
}

// Stage 3: obstacle points are valid and above the floor cut; valid points under the cut are
// remembered (the strip at an obstacle's foot is among them). Then organized connected
// components: 4-neighbours on the grid join when closer than the tolerance, which grows with
// depth (noise and pixel footprint).
std::vector<std::vector<int>> ObstacleDetector::Impl::cluster(const FloorPlane& floor,
                                                              const Vector3d& camera) {
  const DetectorOptions& o = options;
  const std::size_t n = points.size();
  under_cut.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!valid[i]) continue;
    height[i] = floor.height(points[i]);
    if (height[i] <= o.min_height) {
      valid[i] = 0;
      under_cut[i] = 1;
    }
  }
  parent.resize(n);
  std::iota(parent.begin(), parent.end(), 0);
  for (int gv = 0; gv < gh; ++gv) {
    for (int gu = 0; gu < gw; ++gu) {
      const int i = gv * gw + gu;
      if (!valid[static_cast<std::size_t>(i)]) continue;
      const Vector3d& p = points[static_cast<std::size_t>(i)];
      const double tol = o.cluster_tolerance + 0.02 * (p - camera).norm();
      for (const int j : {gu + 1 < gw ? i + 1 : -1, gv + 1 < gh ? i + gw : -1}) {
        if (j < 0 || !valid[static_cast<std::size_t>(j)]) continue;
        if ((points[static_cast<std::size_t>(j)] - p).squaredNorm() < tol * tol)
          unite(parent, i, j);
      }
    }
  }
  std::vector<std::vector<int>> clusters;
  std::vector<int> cluster_of(n, -1);
  for (int i = 0; i < static_cast<int>(n); ++i) {
    if (!valid[static_cast<std::size_t>(i)]) continue;
    const int r = find_root(parent, i);
    if (cluster_of[static_cast<std::size_t>(r)] < 0) {
      cluster_of[static_cast<std::size_t>(r)] = static_cast<int>(clusters.size());
      clusters.emplace_back();
    }
    clusters[static_cast<std::size_t>(cluster_of[static_cast<std::size_t>(r)])].push_back(i);
  }
  return clusters;
}

// Stage 4, per cluster: what the frame says about it (its points, the strip at its foot, the
// dropouts and shadows it may hide), then the fitting recipe (fit_obstacle). False for clusters
// too small or too low to matter.
bool ObstacleDetector::Impl::fit_cluster(const std::vector<int>& c, int stamp,
                                         const FrameObstacles& frame, const datasets::Intrinsics& K,
                                         DetectedObstacle& ob) {
  const DetectorOptions& o = options;
  if (static_cast<int>(c.size()) < o.min_points) return false;
  double top = 0.0;
  for (int i : c) top = std::max(top, height[static_cast<std::size_t>(i)]);
  if (top < o.min_obstacle_height) return false;
  const Eigen::Isometry3d& X_WC = frame.X_WC;
  const Vector3d camera = X_WC.translation();
  const FloorPlane& floor = frame.floor;
  const bool have_floor = floor.offset > -1e8;
  cloud.clear();
  double far = 0.0;
  for (int i : c) {
    const Vector3d& p = points[static_cast<std::size_t>(i)];
    cloud.push_back(p);
    far = std::max(far, (p - camera).norm());
  }
  // Neighbouring cluster points are at most this far apart: the spacing of unseen points.
  const double spacing = o.cluster_tolerance + 0.02 * far;
  strip.clear();
  if (have_floor) add_strip(c, stamp, gw, gh, o.min_height + o.floor_band, floor, camera, o, strip);
  unseen.clear();
  if (have_floor && o.dropout_reach > 0) {
    // The stretch starts no nearer to the camera along the floor than the cluster's nearest
    // point, less a slack. (Along the floor, not in optical depth: for a camera looking down,
    // the plane of equal optical depth through an obstacle's foot leans towards the camera, so
    // at the obstacle's top it lies well in front of an upright front face.)
    double r_near = std::numeric_limits<double>::infinity();
    for (int i : c) {
      const Vector3d v = points[static_cast<std::size_t>(i)] - camera;
      r_near = std::min(r_near, (v - floor.normal.dot(v) * floor.normal).norm());
    }
    r_near = std::max(0.0, r_near - o.dropout_near_slack);
    build_shadow_views(c, stamp, gw, X_WC, K, o);
    add_dropouts(c, stamp, gw, gh, top, r_near, spacing, floor, X_WC, K, o, unseen);
  }
  if (have_floor && o.shadow_side_contours) {
    add_side_shadows(c, gw, spacing, floor, camera, o, unseen);
  }
  // Bounded time: a huge cluster is fitted on its occupied cells' centres, every point within
  // half a cell's diagonal of its centre, which the margin takes up.
  FitOptions fo = fit_options;
  reduced_from = 0;
  if (static_cast<int>(cloud.size() + strip.size() + unseen.size()) > o.max_fit_points) {
    reduced_from = static_cast<int>(cloud.size() + strip.size() + unseen.size());
    double cell = o.fit_cell;
    std::vector<Vector3d> sets[3];
    for (;;) {
      std::unordered_set<std::uint64_t> seen;
      auto reduce = [&](const std::vector<Vector3d>& from, std::vector<Vector3d>& to) {
        to.clear();
        for (const Vector3d& p : from) {
          const Eigen::Array3d k = (p.array() / cell).floor();
          // 21 bits per axis: cells within 10 km at 1 cm stay distinct.
          auto bits = [](double i) {
            return static_cast<std::uint64_t>(static_cast<std::int64_t>(i)) & 0x1fffffu;
          };
          const std::uint64_t key = bits(k.x()) << 42 | bits(k.y()) << 21 | bits(k.z());
          if (seen.insert(key).second) to.push_back((k + 0.5).matrix() * cell);
        }
      };
      reduce(cloud, sets[0]);
      reduce(strip, sets[1]);
      reduce(unseen, sets[2]);
      if (static_cast<int>(sets[0].size() + sets[1].size() + sets[2].size()) <= o.max_fit_points)
        break;
      cell *= 2.0;
    }
    cloud.swap(sets[0]);
    strip.swap(sets[1]);
    unseen.swap(sets[2]);
    fo.margin = fit_margin(far, fit_options) + 0.5 * std::sqrt(3.0) * cell;
    reduced_points = static_cast<int>(cloud.size() + strip.size() + unseen.size());
    reduced_cell = cell;
  }
  ObstaclePoints in;
  in.measured = cloud;
  in.strip = strip;
  in.unseen = unseen;
  in.range = far;
  const ObstacleFit fit = fit_obstacle(in, floor, fo);
  ob.points = static_cast<int>(c.size());
  ob.range = far;
  ob.ssvs = fit.ssvs;
  ob.kind = fit.kind;
  ob.volume = fit.volume;
  ob.box = fit.box;
  if (o.keep_clouds) {
    ob.cloud = cloud;
    ob.strip = strip;
    ob.unseen = unseen;
  }
  return true;
}

FrameObstacles ObstacleDetector::detect(const datasets::Frame& frame) {
  Impl& im = *impl_;
  frame.validate("ObstacleDetector");
  FrameObstacles out;
  out.timestamp = frame.timestamp;
  out.pose_known = frame.X_WC.has_value();
  out.valid_points = im.sample_grid(frame);
  if (out.valid_points == 0) {
    out.note = "no valid depth in the frame";
    return out;
  }
  if (im.options.dropout_reach > 0) im.keep_enclosed_dropouts(im.gw, im.gh);
  if (im.options.keep_clouds && out.pose_known) im.keep_seen_depth(frame, out.seen);
  im.place_in_world(frame, out);
  const std::vector<std::vector<int>> clusters = im.cluster(out.floor, out.X_WC.translation());
  const std::size_t n = im.points.size();
  im.strip_stamp.assign(n, -1);
  im.dropout_stamp.assign(n, -1);
  im.cluster_stamp.assign(n, -1);
  int stamp = 0;
  for (const auto& c : clusters) {
    DetectedObstacle ob;
    if (im.fit_cluster(c, stamp++, out, frame.intrinsics, ob)) {
      if (im.reduced_from > 0) {
        char text[200];
        std::snprintf(text, sizeof text,
                      "%sobstacle %zu: %d points fitted as %d cells of %.0f mm (max_fit_points)",
                      out.note.empty() ? "" : "; ", out.obstacles.size() + 1, im.reduced_from,
                      im.reduced_points, 1000.0 * im.reduced_cell);
        out.note += text;
      }
      out.obstacles.push_back(std::move(ob));
    }
  }
  if (out.obstacles.empty() && out.note.empty()) out.note = "no obstacle above the floor";
  return out;
}

}  // namespace hurdle::perception
