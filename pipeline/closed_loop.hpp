#pragma once

/// @file
/// The closed loop from the head camera to the feet (`hurdle run`): a simulated clock; the
/// controller every 2 ms (walking::OnlineWalk); the head camera, posed by the robot's kinematics
/// at that instant, renders a depth frame of the true scene (Embree) through the seeded Kinect
/// model at the sensor's rate; the obstacle detector and tracker turn it into an environment
/// update that reaches the walk after a modelled latency. Obstacles the camera has not seen do
/// not exist for the robot. At the end the walk is checked against the true scene.

#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "datasets/frame.hpp"
#include "datasets/scene.hpp"
#include "geometry/bounding_box.hpp"
#include "geometry/ssv.hpp"
#include "perception/obstacle_detector.hpp"
#include "perception/tracker.hpp"
#include "pipeline/ground_truth.hpp"
#include "walking/collision_model.hpp"
#include "walking/robot_model.hpp"
#include "walking/walk.hpp"

namespace hurdle::pipeline {

struct ClosedLoopOptions {
  double camera_rate_hz = 30.0;  ///< frames per second of simulated time
  /// [s] from a frame's exposure until its environment update reaches the walk.
  double latency_s = 0.05;
  /// true: the latency is the frame's measured perception time (detector and tracker wall time)
  /// instead of latency_s.
  bool measured_latency = false;
  /// The robot stands and looks this long before its first step [s], each frame's update
  /// reaching the walk before the next (it stands still): the footsteps the pattern generator
  /// needs at t = 0 are committed then.
  double look_s = 0.2;
  /// ... and until this many frames were perceived (dropped frames do not count; at most 10 s).
  int look_frames = 4;
  bool sensor_noise = true;         ///< datasets::SensorModel::kinect(); false: exact renders
  unsigned seed = 1;                ///< of the sensor model
  datasets::Intrinsics intrinsics;  ///< default 640x480, 525 px (the Kinect's)
  /// [m] walked; <= 0: a metre past the farthest obstacle (as `hurdle eval`).
  double distance = 0.0;
  double step_length = 0.3;  ///< of the approach steps [m] (as `hurdle eval`)
  /// Stop the simulation at this walk time [s]; <= 0: when the walk ends.
  double max_time_s = 0.0;
  /// The walk's options; default as `hurdle eval` (RCA controller, SSTA and RCA).
  walking::WalkOptions walk = default_walk_options();
  /// [rad] the head_tilt joint (positive up): at -15 degrees the head camera looks 48 degrees
  /// down and sees the floor from about 0.5 m to 4 m ahead, so that an obstacle stays in view
  /// until the robot is about to step over it (at 0, 33 degrees down, the view starts 1.1 m
  /// ahead: exp1's box is at its lower border from the start).
  double head_tilt = -15.0 * 3.14159265358979323846 / 180.0;
  /// Gaze: at each frame the head tilts down (from head_tilt, never up beyond it) so that the
  /// nearest perceived obstacle ahead stays in view as the robot comes close and while it waits
  /// in front of one: its near foot on the floor (or the floor just ahead of the camera, once
  /// the camera is over it) is aimed at gaze_below of the half vertical field of view below the
  /// image centre. A near view sees more of the floor behind an obstacle, so its model shrinks
  /// to what the obstacle hides from above (at -15 degrees the view starts 0.5 m ahead and the
  /// robot stops in front of an obstacle it no longer sees). Only the robot's own perception is
  /// used. The simulated camera does not see the robot's own body; a real one looking this low
  /// sees the feet, which its frames would have to mask.
  bool gaze = true;
  double gaze_below = 0.5;
  /// [rad] the lowest head tilt the gaze takes (lola.urdf: the camera then looks 76 degrees down)
  double gaze_lowest_tilt = -0.75;
  /// [m] obstacles whose near edge is farther ahead of the camera than this are not looked at
  double gaze_range = 2.0;
  /// Steps in place the robot makes in front of an obstacle SSTA finds too large before it stops
  /// for good (walking::OnlineWalkOptions::wait_steps): a model seen from afar is larger than the
  /// obstacle (exp2's prism: its shadow and dropouts behind it until the camera looks over it).
  int wait_steps = 4;
  /// keep_clouds is forced on (the tracker needs them). Measured on exp2 (QVGA, 10 Hz): its
  /// prism, seen from in front, shows only its front face (the sides are edge-on to the camera
  /// and drop out), so its model is 4 cm deep where the prism is 9 cm, and the right foot's
  /// swing around it touches its back edge at landing; with shadow_side_contours on, the model
  /// grows to 0.9 m deep and SSTA stops before it (too large). Neither is right yet: the
  /// default stays the detector's.
  perception::DetectorOptions detector = default_detector_options();
  perception::TrackerOptions tracker = default_tracker_options();
  /// Per tracked obstacle the walk gets the fit of median volume among its last this many
  /// frames (the tracker's refits flicker between candidate SSV sets; 1: every frame's own fit).
  int model_window = 5;
  /// Faults: each frame is dropped (never delivered) with this probability (seeded), and every
  /// blank_every-th frame (0: none) has no valid depth.
  double drop_probability = 0.0;
  int blank_every = 0;
  /// Fault: the sensor model's depth noise (sigma per z^2) times this (1: the Kinect's).
  double noise_scale = 1.0;
  /// Fault: every burst_every-th frame (0: none), this fraction of its valid pixels are flying
  /// pixels, at depths drawn uniformly from the sensor's range (seeded).
  int burst_every = 0;
  double burst_fraction = 0.05;
  /// Fault: each frame's update arrives late_s later than its latency with this probability
  /// (seeded; updates still arrive in the order their frames were taken).
  double late_probability = 0.0;
  double late_s = 0.3;
  /// Points kept of the last frames for the 3D report (PerceivedScene::cloud_W).
  int cloud_points = 20000;
  int cloud_frames = 3;
  /// The Kinect's 320x240 depth mode (262.5 px focal length), the detector on every pixel (as
  /// on every second one at 640x480).
  void use_kinect_qvga();
  static walking::WalkOptions default_walk_options();
  static perception::DetectorOptions default_detector_options();
  /// The tracker's defaults with carve_unseen on: a static obstacle keeps what no view saw past
  /// (exp2's prism keeps the space behind its ridge, hidden from every view; without it the
  /// views near the prism cut its model down to the front face, and the swing around that
  /// model lands on the prism's back edge).
  static perception::TrackerOptions default_tracker_options();
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// Median and worst of one stage's wall times [ms].
struct StageTiming {
  int count = 0;
  double median_ms = 0.0;
  double max_ms = 0.0;
  double total_ms = 0.0;
};

/// One true obstacle's SSTA decision with perception and on its true geometry.
struct DecisionComparison {
  int scene_id = -1;                        ///< the scene's obstacle
  long long perceived_id = -1;              ///< the tracked obstacle matched to it (-1: none)
  std::string perceived = "not perceived";  ///< e.g. "overcome (left: around, right: over)"
  std::string truth;
  bool same = false;         ///< the same ObstacleDecision (beside, overcome, too large)
  bool same_swings = false;  ///< and the same swing mode of each foot
};

/// What perception saw, for a 3D report: the tracked obstacles' SSVs and a subsampled cloud of
/// the last frames, in W.
struct PerceivedObstacle {
  long long id = 0;
  std::string kind;  ///< of the fit
  std::vector<geometry::Ssv> ssvs_W;
  geometry::GravityAlignedBox box;
};
struct PerceivedScene {
  std::vector<PerceivedObstacle> obstacles;
  std::vector<Eigen::Vector3f> cloud_W;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();  ///< the last frame's camera
};

struct ClosedLoopResult {
  std::string scene;
  /// "closed loop" or "recorded dataset (open loop: the walk plans on what the recording saw)".
  std::string mode;
  walking::WalkLog log;  ///< the report's clearance and contacts are the ground truth's
  GroundTruthReport truth;
  bool truth_checked = false;  ///< false: no true scene (a recording without scene.json)
  std::vector<DecisionComparison> decisions;
  /// Every true obstacle SSTA plans for decided alike (DecisionComparison::same), no phantom.
  bool decisions_match = true;
  StageTiming render, perception, replan, control;
  int frames = 0;          ///< delivered to perception
  int frames_dropped = 0;  ///< by the fault injection
  /// Frames delivered with a burst of flying pixels (burst_every; at least one pixel changed)
  /// and blank (blank_every).
  int frames_burst = 0, frames_blank = 0;
  int updates_late = 0;    ///< environment updates delayed by the fault injection (late_s)
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  double real_time_factor = 0.0;  ///< simulated time / wall time
  PerceivedScene perceived;
  /// The walk's SSTA re-plans: walk time, committed footsteps, adopted, footsteps planned after
  /// them, why not adopted / why the plan stops early.
  struct Replan {
    double t = 0.0;
    int committed = 0, planned = 0;
    bool adopted = false;
    std::string note;
  };
  std::vector<Replan> replans;
};

/// Walks `scene` with perception in the loop. `progress(t, total)` is called every simulated
/// 0.1 s with the walk time and its planned length [s]. Throws std::invalid_argument on bad
/// options.
ClosedLoopResult run_closed_loop(const datasets::Scene& scene, const walking::RobotModel& model,
                                 const walking::CollisionModel& collision,
                                 const ClosedLoopOptions& options,
                                 const std::function<void(double, double)>& progress = {});

/// Perceives a recorded TUM-layout dataset (datasets::FrameReader; frames need camera poses)
/// into tracked obstacles, then plans and walks through what was perceived: open loop over the
/// recorded frames, every obstacle known from t = 0. With the dataset's scene.json the walk is
/// checked against it and the decisions compared with the true geometry's. `progress(done,
/// total)` per frame.
ClosedLoopResult run_dataset_walk(const std::filesystem::path& dir,
                                  const walking::RobotModel& model,
                                  const walking::CollisionModel& collision,
                                  const ClosedLoopOptions& options,
                                  const std::function<void(int, int)>& progress = {});

/// The head camera's optical frame (z forward, x right, y down) in W for the robot's state: the
/// model's `head_camera` body (lola.urdf mounts it in that convention). Throws
/// std::out_of_range if the model has no such body.
Eigen::Isometry3d head_camera_pose(const walking::RobotModel& model,
                                   const walking::KinematicsData& kinematics);

/// The head tilt [rad] the gaze aims at (ClosedLoopOptions::gaze) for the head camera at X_WC
/// (optical frame, z forward; the floor at z = 0, walking along +x) with the head tilted at
/// `tilt_now`, given the perceived obstacles' boxes in W: the nearest whose far edge is ahead
/// of the camera, within gaze_range and half a metre of the camera's y. options.head_tilt
/// when there is none.
double gaze_tilt(const Eigen::Isometry3d& X_WC, double tilt_now, const datasets::Intrinsics& K,
                 std::span<const geometry::GravityAlignedBox> obstacles,
                 const ClosedLoopOptions& options);

/// "overcome (left: around, right: over)", "step beside (right: around)", "too large", ...
std::string describe(const walking::ObstaclePlan& plan);

/// The result as JSON text: the walk report's keys (as report.json of write_walk) plus
/// "closed_loop": mode, stage timings, decisions perceived vs true, frames, real-time factor.
std::string closed_loop_json(const ClosedLoopResult& result, const std::string& walk_report_json);

}  // namespace hurdle::pipeline
