#pragma once

/// @file
/// report.html: one self-contained page (no network when viewed) that shows a walk in 3D with
/// three.js (inlined at build time): the scene's true obstacle meshes and the floor, the obstacle
/// SSVs the robot walked among (and perceived ones, with the perceived cloud), the robot's
/// collision SSVs and true solids posed frame by frame with play/pause and a time scrubber, the
/// feet's paths; beside it SVG plots of the clearance and of the feet's heights over time, and
/// the walk's summary numbers and SSTA's decisions.

#include <array>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "datasets/scene.hpp"
#include "geometry/ssv.hpp"
#include "geometry/tessellation.hpp"
#include "walking/collision_model.hpp"
#include "walking/robot_model.hpp"
#include "walking/ssta.hpp"
#include "walking/walk.hpp"

namespace hurdle::pipeline {

struct GroundTruthReport;

/// A true obstacle of the scene: its surface in W at t = 0, moving with v_W from move_from [s].
struct ReportMesh {
  int id = 0;
  std::string label;  ///< e.g. "box 1"
  geometry::TriangleMesh mesh_W;
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  double move_from = 0.0;
};

/// A robot segment as drawn: its SSVs and true solids in its body frame B.
struct ReportSegment {
  std::string name;
  std::vector<geometry::Ssv> ssvs_B;
  std::vector<walking::TrueSolid> solids_B;
};

/// The robot at one animation frame: X_WB of every ReportContent::segments entry, in order.
struct ReportFrame {
  double t = 0.0;  ///< [s]
  std::vector<Eigen::Isometry3d> X_WB;
};

/// A time series of a plot: values at ReportContent::series_t, NaN for none.
struct ReportSeries {
  std::string name;    ///< legend text
  std::string colour;  ///< CSS colour
  bool dashed = false;
  std::vector<double> values;
};

/// Everything the page shows. Frames: W (z up, x the walking direction); lengths in m, times in s.
struct ReportContent {
  std::string title = "hurdle walk";
  std::string subtitle;            ///< one line under the title, e.g. the scene and the avoidance
  double floor_half_extent = 3.0;  ///< half the side of the floor square drawn [m]
  std::vector<ReportMesh> obstacle_meshes;
  std::vector<walking::Obstacle> obstacles;            ///< SSVs walked among (W)
  std::vector<walking::Obstacle> perceived_obstacles;  ///< optional: perceived SSVs (W)
  std::vector<Eigen::Vector3d> perceived_points_W;     ///< optional: perceived cloud (W)
  std::vector<ReportSegment> segments;
  std::vector<ReportFrame> frames;  ///< increasing t
  /// The feet's sole paths (0 left, 1 right, walking::Side), in W.
  std::array<std::vector<Eigen::Vector3d>, 2> foot_paths_W;
  /// Plots over series_t [s]: clearance (robot to obstacles) and the feet's heights [m].
  std::vector<double> series_t;
  std::vector<ReportSeries> clearance_m;
  std::vector<ReportSeries> foot_height_m;
  /// Summary rows (label, value with its unit) and SSTA's decisions (one line each).
  std::vector<std::pair<std::string, std::string>> summary;
  std::vector<std::string> decisions;
};

/// Options of from_walk().
struct ReportOptions {
  double frame_rate_hz = 25.0;  ///< animation frames per second of walk time
  double plot_rate_hz = 100.0;  ///< plot samples per second (clearance: least in each interval)
  /// Optional: the walk's ground truth (check_ground_truth); computed by from_walk when null.
  const GroundTruthReport* truth = nullptr;
  std::vector<walking::Obstacle> perceived_obstacles;
  std::vector<Eigen::Vector3d> perceived_points_W;
  std::string title = "hurdle walk";
  std::string subtitle;
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// Fills a report from a walk through `scene` (its true meshes, the walk's obstacle SSVs, the
/// robot's collision SSVs and solids posed by log.states, the clearance series: ground truth and
/// the SSV distance of the collision model, the feet's heights, the report's numbers and SSTA's
/// decisions). Throws std::invalid_argument for an empty log, states and samples of different
/// counts, or bad options.
ReportContent from_walk(const datasets::Scene& scene, const walking::RobotModel& robot,
                        const walking::CollisionModel& collision, const walking::WalkLog& log,
                        const ReportOptions& options = {});

/// Writes the page to `path`. Throws std::runtime_error naming the path if it cannot be written,
/// std::invalid_argument if a frame's pose count differs from the segment count.
void write_report_html(const ReportContent& content, const std::string& path);

/// True if this build inlines three.js (found at configure time, see pipeline/CMakeLists.txt);
/// without it the page shows the plots and numbers and says how to get the 3D view.
bool report_has_3d_view();

}  // namespace hurdle::pipeline
