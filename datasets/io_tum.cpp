// The TUM RGB-D layout: depth.txt, groundtruth.txt, depth/*.png (metres x 5000), camera.json.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "datasets/io.hpp"
#include "datasets/io_internal.hpp"

namespace hurdle::datasets {

namespace fs = std::filesystem;
using namespace io_internal;

namespace {

using json = nlohmann::json;

std::string timestamp_text(double t) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6f", t);
  return buf;
}

Intrinsics tum_default_intrinsics(const fs::path& dir) {
  Intrinsics K;
  const std::string name = fs::absolute(dir).filename().string() + fs::absolute(dir).string();
  auto set = [&](double fx, double fy, double cx, double cy) {
    K.fx = fx;
    K.fy = fy;
    K.cx = cx;
    K.cy = cy;
  };
  if (name.find("freiburg1") != std::string::npos || name.find("fr1") != std::string::npos) {
    set(517.3, 516.5, 318.6, 255.3);
  } else if (name.find("freiburg2") != std::string::npos || name.find("fr2") != std::string::npos) {
    set(520.9, 521.0, 325.1, 249.7);
  } else if (name.find("freiburg3") != std::string::npos || name.find("fr3") != std::string::npos) {
    set(535.4, 539.2, 320.1, 247.6);
  }
  return K;
}

}  // namespace

struct TumWriter::Files {
  std::ofstream depth_txt;
  std::ofstream groundtruth_txt;
};

TumWriter::TumWriter(const fs::path& dir, const Intrinsics& K)
    : dir_(dir),
      K_(K),
      files_(std::make_unique<Files>()),
      last_timestamp_(-std::numeric_limits<double>::infinity()) {
  K_.validate();
  std::error_code ec;
  fs::create_directories(dir_ / "depth", ec);
  if (ec) fail(dir_, "cannot create: " + ec.message());
  files_->depth_txt.open(dir_ / "depth.txt");
  files_->groundtruth_txt.open(dir_ / "groundtruth.txt");
  if (!files_->depth_txt || !files_->groundtruth_txt)
    fail(dir_, "cannot write depth.txt / groundtruth.txt");
  files_->depth_txt << "# depth maps\n# written by hurdle\n# timestamp filename\n";
  files_->groundtruth_txt
      << "# ground truth trajectory (camera optical frame in W)\n# written by hurdle\n"
         "# timestamp tx ty tz qx qy qz qw\n"
      << std::setprecision(9);
  const json cam = {{"fx", K.fx},
                    {"fy", K.fy},
                    {"cx", K.cx},
                    {"cy", K.cy},
                    {"width", K.width},
                    {"height", K.height},
                    {"depth_scale", kTumDepthScale}};
  std::ofstream camera(dir_ / "camera.json");
  camera << cam.dump(2) << '\n';
  if (!camera) fail(dir_ / "camera.json", "cannot write");
}

TumWriter::~TumWriter() = default;

void TumWriter::add(const Frame& f) {
  const Intrinsics& K = f.intrinsics;
  if (K.fx != K_.fx || K.fy != K_.fy || K.cx != K_.cx || K.cy != K_.cy || K.width != K_.width ||
      K.height != K_.height || f.depth.width != K_.width || f.depth.height != K_.height) {
    fail(dir_, "all frames must share the writer's intrinsics and image size");
  }
  if (!(f.timestamp > last_timestamp_)) {
    fail(dir_, "frame timestamps must increase, got " + timestamp_text(f.timestamp) + " after " +
                   timestamp_text(last_timestamp_));
  }
  last_timestamp_ = f.timestamp;
  cv::Mat m(f.depth.height, f.depth.width, CV_16UC1);
  for (int v = 0; v < f.depth.height; ++v) {
    auto* row = m.ptr<std::uint16_t>(v);
    for (int u = 0; u < f.depth.width; ++u) {
      const double units = std::round(static_cast<double>(f.depth.at(u, v)) * kTumDepthScale);
      row[u] = (units > 0 && units <= 65535) ? static_cast<std::uint16_t>(units) : 0;
    }
  }
  const std::string name = "depth/" + timestamp_text(f.timestamp) + ".png";
  if (!cv::imwrite((dir_ / name).string(), m)) fail(dir_ / name, "cannot write");
  files_->depth_txt << timestamp_text(f.timestamp) << ' ' << name << '\n';
  if (f.X_WC) {
    const Eigen::Quaterniond q(f.X_WC->linear());
    const Eigen::Vector3d t = f.X_WC->translation();
    files_->groundtruth_txt << timestamp_text(f.timestamp) << ' ' << t.x() << ' ' << t.y() << ' '
                            << t.z() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z() << ' ' << q.w()
                            << '\n';
  }
  ++frames_;
}

void TumWriter::finish(const std::string& scene_json) {
  files_->depth_txt.flush();
  files_->groundtruth_txt.flush();
  if (!files_->depth_txt || !files_->groundtruth_txt)
    fail(dir_, "writing depth.txt / groundtruth.txt failed");
  if (!scene_json.empty()) {
    std::ofstream scene(dir_ / "scene.json");
    scene << scene_json << '\n';
    if (!scene) fail(dir_ / "scene.json", "cannot write");
  }
}

void write_tum(const fs::path& dir, const Dataset& dataset) {
  if (dataset.frames.empty()) fail(dir, "no frames to write");
  TumWriter writer(dir, dataset.frames.front().intrinsics);
  for (const Frame& f : dataset.frames) writer.add(f);
  writer.finish(dataset.scene_json);
}

namespace io_internal {

FrameIndex index_tum(const fs::path& dir) {
  if (!fs::is_directory(dir)) fail(dir, "expected a TUM dataset folder");
  Intrinsics K = tum_default_intrinsics(dir);
  double scale = 1.0 / kTumDepthScale;
  const fs::path cam = dir / "camera.json";
  if (fs::exists(cam)) {
    std::ifstream f(cam);
    json j;
    try {
      j = json::parse(f);
      K.fx = j.at("fx").get<double>();
      K.fy = j.at("fy").get<double>();
      K.cx = j.at("cx").get<double>();
      K.cy = j.at("cy").get<double>();
      // A whole number of pixels, checked before it becomes an int: nlohmann's get<int>()
      // converts a float such as 3e108 to int, which is undefined behaviour.
      const auto pixels = [&](const char* key) {
        const json& v = j.at(key);
        const double n = v.is_number() ? v.get<double>() : 0.0;
        if (!v.is_number_integer() || !(n >= 1.0 && n <= 100000.0)) {
          throw std::invalid_argument(std::string(key) +
                                      " must be a whole number of pixels in [1, 100000], got " +
                                      v.dump());
        }
        return static_cast<int>(n);
      };
      K.width = pixels("width");
      K.height = pixels("height");
      if (j.contains("depth_scale")) scale = 1.0 / j["depth_scale"].get<double>();
    } catch (const std::exception& e) {
      fail(cam, std::string("expected fx, fy, cx, cy, width, height: ") + e.what());
    }
    try {
      K.validate();
    } catch (const std::exception& e) {
      fail(cam, e.what());
    }
  }

  const fs::path depth_txt = dir / "depth.txt";
  if (!fs::exists(depth_txt))
    fail(depth_txt, "missing: a TUM dataset lists its depth frames in depth.txt");

  // Poses.
  std::vector<std::pair<double, Eigen::Isometry3d>> poses;
  const fs::path gt = dir / "groundtruth.txt";
  if (fs::exists(gt)) {
    double previous = -std::numeric_limits<double>::infinity();
    for (const auto& [n, line] : data_lines(gt)) {
      // strtod, unlike operator>>, reads "nan" and "inf": reported as non-finite below.
      double values[8];
      const char* c = line.c_str();
      int count = 0;
      for (; count < 8; ++count) {
        char* end = nullptr;
        values[count] = std::strtod(c, &end);
        if (end == c) break;
        c = end;
      }
      while (*c == ' ' || *c == '\t') ++c;
      if (count != 8 || *c != '\0') {
        fail_line(gt, n, "expected 'timestamp tx ty tz qx qy qz qw', got '" + line + "'");
      }
      const double t = values[0];
      const double* v = values + 1;
      for (double x : values) {
        if (!std::isfinite(x)) fail_line(gt, n, "pose has a non-finite value: '" + line + "'");
      }
      const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
      if (std::abs(q.norm() - 1.0) > 1e-3) {
        fail_line(gt, n, "expected a unit quaternion, got norm " + std::to_string(q.norm()));
      }
      if (!(t > previous)) fail_line(gt, n, "timestamps out of order");
      previous = t;
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.linear() = q.normalized().toRotationMatrix();
      X.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
      poses.emplace_back(t, X);
    }
  }

  // Depth frames (decoded later, one at a time).
  FrameIndex out;
  out.K = K;
  out.scale = scale;
  std::map<std::string, int> listed;
  double previous = -std::numeric_limits<double>::infinity();
  for (const auto& [n, line] : data_lines(depth_txt)) {
    std::istringstream s(line);
    double t;
    std::string file, extra;
    if (!(s >> t >> file) || (s >> extra) || !std::isfinite(t)) {
      fail_line(depth_txt, n, "expected 'timestamp filename', got '" + line + "'");
    }
    if (!(t > previous)) fail_line(depth_txt, n, "timestamps out of order");
    previous = t;
    const fs::path png = dir / file;
    if (!fs::exists(png)) fail_line(depth_txt, n, "lists '" + file + "', which does not exist");
    listed[fs::path(file).filename().string()] = n;
    FrameIndex::Entry f{t, png, std::nullopt};
    // Nearest pose within the association window.
    auto it = std::lower_bound(poses.begin(), poses.end(), t,
                               [](const auto& p, double x) { return p.first < x; });
    double best = kTumMaxTimeDifference;
    for (auto c : {it, it == poses.begin() ? poses.end() : std::prev(it)}) {
      if (c != poses.end() && std::abs(c->first - t) <= best) {
        best = std::abs(c->first - t);
        f.X_WC = c->second;
      }
    }
    out.entries.push_back(std::move(f));
  }
  if (out.entries.empty()) fail(depth_txt, "lists no depth frames");
  for (const auto& entry : fs::directory_iterator(dir / "depth")) {
    if (entry.path().extension() == ".png" && !listed.count(entry.path().filename().string())) {
      fail(depth_txt, "does not list depth/" + entry.path().filename().string());
    }
  }
  const fs::path scene = dir / "scene.json";
  if (fs::exists(scene)) {
    std::stringstream s;
    s << std::ifstream(scene).rdbuf();
    out.scene_json = s.str();
  }
  return out;
}

}  // namespace io_internal

Dataset read_tum(const fs::path& dir) {
  const FrameIndex index = index_tum(dir);
  Dataset out;
  out.scene_json = index.scene_json;
  for (std::size_t i = 0; i < index.entries.size(); ++i) out.frames.push_back(read_entry(index, i));
  return out;
}

}  // namespace hurdle::datasets
