// Perception benchmarks: one 640x480 exp1 frame through the whole chain (floor, clusters, SSV
// fits, boxes), against a plain PCL pipeline on the same frame as the TUM system used it
// (VoxelGrid 1 cm, RANSAC plane, EuclideanClusterExtraction); and the real fixture frames.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <random>
#include <string>

#include <pcl/filters/extract_indices.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include "datasets/embree_scene.hpp"
#include "datasets/io.hpp"
#include "datasets/scene.hpp"
#include "datasets/sensor_model.hpp"
#include "datasets/synth.hpp"
#include "perception/obstacle_detector.hpp"
#include "tools/bench/summary_reporter.hpp"

namespace {

using hurdle::datasets::Frame;

const Frame& exp1_frame() {
  static const Frame f = [] {
    const hurdle::datasets::EmbreeScene es(hurdle::datasets::builtin_scene("exp1"));
    Frame frame;
    frame.X_WC = hurdle::datasets::CameraPath{Eigen::Vector3d(-0.6, 0, 1.75)}.pose_at(0.0);
    std::vector<float> incidence;
    frame.depth = es.render(frame.intrinsics, *frame.X_WC, nullptr, &incidence);
    std::mt19937 rng(1);
    hurdle::datasets::SensorModel::kinect().apply(frame.depth, incidence, frame.intrinsics, rng);
    return frame;
  }();
  return f;
}

// The whole chain on the exp1 frame with the given detector options.
void run_exp1(benchmark::State& state, const hurdle::perception::DetectorOptions& options) {
  hurdle::perception::ObstacleDetector detector(options);
  std::size_t obstacles = 0;
  for (auto _ : state) {
    auto r = detector.detect(exp1_frame());
    obstacles = r.obstacles.size();
    benchmark::DoNotOptimize(r);
  }
  state.counters["obstacles"] = static_cast<double>(obstacles);
}

void hurdle_exp1(benchmark::State& state) { run_exp1(state, {}); }
BENCHMARK(hurdle_exp1)->Unit(benchmark::kMillisecond);

// The same with single-SSV fits only (no sets after splitting): what the sets cost.
void hurdle_exp1_single_ssv(benchmark::State& state) {
  hurdle::perception::DetectorOptions options;
  options.max_ssvs = 1;
  run_exp1(state, options);
}
BENCHMARK(hurdle_exp1_single_ssv)->Unit(benchmark::kMillisecond);

// The same with the floor refined to its fixed point (DetectorOptions::refine_floor).
void hurdle_exp1_refined_floor(benchmark::State& state) {
  hurdle::perception::DetectorOptions options;
  options.refine_floor = true;
  run_exp1(state, options);
}
BENCHMARK(hurdle_exp1_refined_floor)->Unit(benchmark::kMillisecond);

// The plain PCL pipeline: world-frame cloud, VoxelGrid 1 cm, RANSAC plane (200 iterations,
// 4 cm), floor removed, EuclideanClusterExtraction (3 cm, 100..25000 points).
void pcl_exp1(benchmark::State& state) {
  const Frame& f = exp1_frame();
  std::size_t clusters = 0;
  for (auto _ : state) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    for (int v = 0; v < f.depth.height; ++v) {
      for (int u = 0; u < f.depth.width; ++u) {
        const float z = f.depth.at(u, v);
        if (!(z > 0)) continue;
        const Eigen::Vector3d p = *f.X_WC * hurdle::datasets::back_project(f.intrinsics, u, v, z);
        cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                       static_cast<float>(p.z())));
      }
    }
    pcl::PointCloud<pcl::PointXYZ>::Ptr filtered(new pcl::PointCloud<pcl::PointXYZ>);
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setInputCloud(cloud);
    grid.setLeafSize(0.01f, 0.01f, 0.01f);
    grid.filter(*filtered);
    pcl::SACSegmentation<pcl::PointXYZ> seg;
    seg.setModelType(pcl::SACMODEL_PLANE);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setMaxIterations(200);
    seg.setDistanceThreshold(0.04);
    seg.setInputCloud(filtered);
    pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
    pcl::ModelCoefficients coefficients;
    seg.segment(*inliers, coefficients);
    pcl::PointCloud<pcl::PointXYZ>::Ptr objects(new pcl::PointCloud<pcl::PointXYZ>);
    pcl::ExtractIndices<pcl::PointXYZ> extract;
    extract.setInputCloud(filtered);
    extract.setIndices(inliers);
    extract.setNegative(true);
    extract.filter(*objects);
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    tree->setInputCloud(objects);
    std::vector<pcl::PointIndices> found;
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
    ec.setClusterTolerance(0.03);
    ec.setMinClusterSize(100);
    ec.setMaxClusterSize(25000);
    ec.setSearchMethod(tree);
    ec.setInputCloud(objects);
    ec.extract(found);
    clusters = found.size();
    benchmark::DoNotOptimize(found);
  }
  state.counters["clusters"] = static_cast<double>(clusters);
}
BENCHMARK(pcl_exp1)->Unit(benchmark::kMillisecond);

void hurdle_real(benchmark::State& state, int max_ssvs, bool refine_floor = false) {
  const std::filesystem::path dir =
      std::filesystem::path(HURDLE_SOURCE_DIR) / ".." / "shared" / "fixtures" / "real";
  const std::filesystem::path pcd = dir / "frame_20121214T142255.814212.pcd";
  if (!std::filesystem::exists(pcd)) {
    state.SkipWithError("../shared/fixtures/real is absent");
    return;
  }
  const Frame f = hurdle::datasets::read_pcd(pcd);
  hurdle::perception::DetectorOptions options;
  options.max_ssvs = max_ssvs;
  options.refine_floor = refine_floor;
  hurdle::perception::ObstacleDetector detector(options);
  std::size_t obstacles = 0;
  for (auto _ : state) {
    auto r = detector.detect(f);
    obstacles = r.obstacles.size();
    benchmark::DoNotOptimize(r);
  }
  state.counters["obstacles"] = static_cast<double>(obstacles);
}
BENCHMARK_CAPTURE(hurdle_real, sets, 3)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(hurdle_real, single_ssv, 1)->Unit(benchmark::kMillisecond);
// With the floor refined to its fixed point (DetectorOptions::refine_floor; RANSAC on fewer
// points).
BENCHMARK_CAPTURE(hurdle_real, sets_refined_floor, 3, true)->Unit(benchmark::kMillisecond);

void adversarial(benchmark::State& state, hurdle::datasets::Adversarial kind) {
  const Frame f = hurdle::datasets::adversarial_frame(kind);
  hurdle::perception::ObstacleDetector detector;
  std::size_t obstacles = 0;
  for (auto _ : state) {
    auto r = detector.detect(f);
    obstacles = r.obstacles.size();
    benchmark::DoNotOptimize(r);
  }
  state.counters["obstacles"] = static_cast<double>(obstacles);
}
BENCHMARK_CAPTURE(adversarial, noise, hurdle::datasets::Adversarial::kNoise)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(adversarial, wall_0_4m, hurdle::datasets::Adversarial::kWall)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(adversarial, tiny_clusters, hurdle::datasets::Adversarial::kTinyClusters)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(adversarial, one_cluster, hurdle::datasets::Adversarial::kOneCluster)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(adversarial, flying_pixels, hurdle::datasets::Adversarial::kFlyingPixels)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(adversarial, empty, hurdle::datasets::Adversarial::kEmpty)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(adversarial, non_finite, hurdle::datasets::Adversarial::kNonFinite)
    ->Unit(benchmark::kMillisecond);

// What a timed frame's obstacles look like (printed beside the times): each one's measured box,
// the top of its SSVs above the box's and their volume over the box's (W's z is up from the
// floor, with a pose or in the floor frame made without one).
void print_fits(const char* what, const hurdle::perception::FrameObstacles& r) {
  std::printf("%s: %zu obstacles\n", what, r.obstacles.size());
  for (const auto& o : r.obstacles) {
    double top = -std::numeric_limits<double>::infinity();
    for (const auto& s : o.ssvs) {
      for (int i = 0; i < s.vertex_count(); ++i) top = std::max(top, s.vertex(i).z() + s.radius());
    }
    const Eigen::Vector3d& b = o.box.size;
    std::printf(
        "  box %.3f high, %.3f x %.3f m | %-8s | SSV top %+.3f m above it | volume %.2fx the box\n",
        o.box.top(), b.x(), b.y(), o.kind, top - o.box.top(),
        o.volume / std::max(1e-12, b.x() * b.y() * b.z()));
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  hurdle::bench::SummaryReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const double ours = reporter.ns("hurdle_exp1") / 1e6, theirs = reporter.ns("pcl_exp1") / 1e6;
  if (ours > 0 && theirs > 0) {
    std::printf(
        "\nexp1 VGA frame to obstacles: hurdle %.2f ms (target < 5 ms: %s), plain PCL pipeline "
        "%.2f ms, "
        "ratio %.1fx (target >= 10x: %s)\n",
        ours, ours < 5.0 ? "met" : "MISSED", theirs, theirs / ours,
        theirs / ours >= 10.0 ? "met" : "MISSED");
  }
  const double real = reporter.ns("hurdle_real/sets") / 1e6;
  if (real > 0) {
    std::printf("recorded frame to obstacles: hurdle %.2f ms (target < 10 ms: %s)\n", real,
                real < 10.0 ? "met" : "MISSED");
  }
  const double refined = reporter.ns("hurdle_real/sets_refined_floor") / 1e6;
  const double exp1_refined = reporter.ns("hurdle_exp1_refined_floor") / 1e6;
  if (refined > 0 && exp1_refined > 0) {
    std::printf("with the floor refined to its fixed point: exp1 %.2f ms, recorded frame %.2f ms\n",
                exp1_refined, refined);
  }
  // The accuracy beside the speed: the exp1 box is 0.161 m high, 0.08 x 0.35 m.
  print_fits("exp1 Kinect frame (true box 0.161 high, 0.080 x 0.350 m)",
             hurdle::perception::ObstacleDetector().detect(exp1_frame()));
  const std::filesystem::path pcd = std::filesystem::path(HURDLE_SOURCE_DIR) / ".." / "shared" /
                                    "fixtures" / "real" / "frame_20121214T142255.814212.pcd";
  if (std::filesystem::exists(pcd)) {
    print_fits("recorded frame",
               hurdle::perception::ObstacleDetector().detect(hurdle::datasets::read_pcd(pcd)));
  }
  // Perception's worst case on the frames built to be hard, beside the median.
  std::vector<std::pair<double, std::string>> hard;
  for (const char* name : {"noise", "wall_0_4m", "tiny_clusters", "one_cluster", "flying_pixels",
                           "empty", "non_finite"}) {
    const double ms = reporter.ns(std::string("adversarial/") + name) / 1e6;
    if (ms > 0) hard.emplace_back(ms, name);
  }
  if (!hard.empty()) {
    std::sort(hard.begin(), hard.end());
    const auto& worst = hard.back();
    std::printf("adversarial frames: median %.2f ms, worst %.2f ms (%s; target < 33 ms: %s)%s\n",
                hard[hard.size() / 2].first, worst.first, worst.second.c_str(),
                worst.first < 33.0 ? "met" : "MISSED",
                ours > 0 ? (" = " + std::to_string(worst.first / ours).substr(0, 4) +
                            "x the exp1 frame in this run")
                               .c_str()
                         : "");
  }
  benchmark::Shutdown();
  return 0;
}
