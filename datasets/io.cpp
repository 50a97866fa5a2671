#include "datasets/io.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace hurdle::datasets {
namespace fs = std::filesystem;
namespace {

using json = nlohmann::json;

[[noreturn]] void fail(const fs::path& file, const std::string& what) {
  throw std::runtime_error("'" + file.string() + "': " + what);
}
[[noreturn]] void fail_line(const fs::path& file, int line, const std::string& what) {
  throw std::runtime_error("'" + file.string() + "' line " + std::to_string(line) + ": " + what);
}

std::string timestamp_text(double t) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6f", t);
  return buf;
}

std::string cv_type_name(int type) {
  const int depth = CV_MAT_DEPTH(type);
  const char* names[] = {"8-bit unsigned", "8-bit signed", "16-bit unsigned", "16-bit signed",
                         "32-bit signed",  "32-bit float", "64-bit float",    "16-bit float"};
  return std::string(depth >= 0 && depth < 8 ? names[depth] : "unknown") + " " +
         std::to_string(CV_MAT_CN(type)) + "-channel";
}

// The non-comment lines of a TUM text file with their line numbers.
std::vector<std::pair<int, std::string>> data_lines(const fs::path& path) {
  std::ifstream f(path);
  if (!f) fail(path, "cannot open");
  std::vector<std::pair<int, std::string>> out;
  std::string line;
  int n = 0;
  while (std::getline(f, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    out.emplace_back(n, line);
  }
  return out;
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

Frame depth_from_mat(const cv::Mat& m, const fs::path& path, const Intrinsics& K, double scale,
                     double timestamp) {
  if (m.empty()) fail(path, "cannot be decoded as an image (missing, truncated or corrupt)");
  if (m.type() != CV_16UC1) {
    fail(path, "expected a 16-bit unsigned 1-channel depth image, got " + cv_type_name(m.type()));
  }
  if (m.cols != K.width || m.rows != K.height) {
    fail(path, "expected " + std::to_string(K.width) + "x" + std::to_string(K.height) +
                   " pixels, got " + std::to_string(m.cols) + "x" + std::to_string(m.rows));
  }
  Frame f;
  f.timestamp = timestamp;
  f.intrinsics = K;
  f.depth = DepthImage(m.cols, m.rows);
  for (int v = 0; v < m.rows; ++v) {
    const auto* row = m.ptr<std::uint16_t>(v);
    for (int u = 0; u < m.cols; ++u) f.depth.at(u, v) = static_cast<float>(row[u] * scale);
  }
  return f;
}

double xml_field(const std::string& block, const std::string& tag, const fs::path& path) {
  const std::string open = "<" + tag + ">", close = "</" + tag + ">";
  const auto a = block.find(open);
  const auto b = block.find(close);
  if (a == std::string::npos || b == std::string::npos || b < a) {
    fail(path, "expected a <" + tag + "> field in its <depth> block");
  }
  const std::string text = block.substr(a + open.size(), b - a - open.size());
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || !std::isfinite(v))
    fail(path, "<" + tag + ">: expected a number, got '" + text + "'");
  return v;
}

struct TumEntry {
  double timestamp;
  fs::path file;
  std::optional<Eigen::Isometry3d> X_WC;
};

// A dataset's frames without their pixels: what FrameReader and read_tum() share.
struct TumIndex {
  enum class Kind { kTum, kPcd, kImage } kind = Kind::kTum;
  std::vector<TumEntry> entries;
  Intrinsics K;
  double scale = 1.0 / kTumDepthScale;
  std::string scene_json;
};

Frame read_entry(const TumIndex& index, std::size_t i);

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

TumIndex index_tum(const fs::path& dir) {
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
      K.width = j.at("width").get<int>();
      K.height = j.at("height").get<int>();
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
  TumIndex out;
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
    TumEntry f{t, png, std::nullopt};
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

Dataset read_tum(const fs::path& dir) {
  const TumIndex index = index_tum(dir);
  Dataset out;
  out.scene_json = index.scene_json;
  for (std::size_t i = 0; i < index.entries.size(); ++i) out.frames.push_back(read_entry(index, i));
  return out;
}

Intrinsics read_intrinsics_xml(const fs::path& path, int width, int height, double* depth_scale) {
  std::ifstream f(path);
  if (!f) fail(path, "cannot open intrinsics file");
  std::stringstream s;
  s << f.rdbuf();
  const std::string text = s.str();
  const auto a = text.find("<depth>");
  const auto b = text.find("</depth>");
  if (a == std::string::npos || b == std::string::npos)
    fail(path, "expected a <depth> ... </depth> block");
  const std::string block = text.substr(a, b - a);
  Intrinsics K;
  K.fx = xml_field(block, "focal_length_x", path);
  K.fy = xml_field(block, "focal_length_y", path);
  K.cx = xml_field(block, "principal_point_x", path);
  K.cy = xml_field(block, "principal_point_y", path);
  K.width = width;
  K.height = height;
  if (depth_scale) {
    *depth_scale = block.find("<z_multiplication_factor>") != std::string::npos
                       ? xml_field(block, "z_multiplication_factor", path)
                       : 0.001;
  }
  try {
    K.validate();
  } catch (const std::exception& e) {
    fail(path, e.what());
  }
  return K;
}

Frame read_depth_image(const fs::path& path, const Intrinsics& K, double metres_per_unit,
                       double timestamp) {
  K.validate();
  if (!(metres_per_unit > 0) || !std::isfinite(metres_per_unit)) {
    fail(path, "metres per unit must be finite and > 0, got " + std::to_string(metres_per_unit));
  }
  if (!fs::exists(path)) fail(path, "no such file");
  return depth_from_mat(cv::imread(path.string(), cv::IMREAD_UNCHANGED), path, K, metres_per_unit,
                        timestamp);
}

Frame read_pcd(const fs::path& path, double timestamp) {
  if (!fs::exists(path)) fail(path, "no such file");
  pcl::PCDReader reader;
  // Check the header first: PCL's conversion indexes element 0 of an empty cloud (undefined
  // behaviour) when a malformed header announces no points.
  {
    pcl::PCLPointCloud2 header;
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    int version = 0, data_type = 0;
    unsigned int data_index = 0;
    if (reader.readHeader(path.string(), header, origin, orientation, version, data_type,
                          data_index) != 0) {
      fail(path, "cannot be read as a PCD file (bad header)");
    }
    bool x = false, y = false, z = false;
    for (const auto& f : header.fields) {
      x = x || f.name == "x";
      y = y || f.name == "y";
      z = z || f.name == "z";
    }
    if (!x || !y || !z) fail(path, "expected fields x, y and z in the PCD header");
    if (static_cast<std::uint64_t>(header.width) * header.height == 0) {
      fail(path, "the PCD header announces no points (" + std::to_string(header.width) + "x" +
                     std::to_string(header.height) + ")");
    }
  }
  pcl::PointCloud<pcl::PointXYZ> cloud;
  if (reader.read(path.string(), cloud) != 0) fail(path, "cannot be read as a PCD file");
  if (cloud.empty()) fail(path, "holds no points");
  if (cloud.height <= 1 || cloud.width <= 1) {
    fail(path, "expected an organized cloud (width x height), got " + std::to_string(cloud.width) +
                   "x" + std::to_string(cloud.height));
  }
  const int w = static_cast<int>(cloud.width), h = static_cast<int>(cloud.height);
  // Least squares for u = fx (x / z) + cx and v = fy (y / z) + cy over the valid points.
  Eigen::Matrix2d Au = Eigen::Matrix2d::Zero(), Av = Eigen::Matrix2d::Zero();
  Eigen::Vector2d bu = Eigen::Vector2d::Zero(), bv = Eigen::Vector2d::Zero();
  int valid = 0;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const auto& p = cloud.at(u, v);
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || p.z <= 0) continue;
      const Eigen::Vector2d xu(p.x / p.z, 1.0), yv(p.y / p.z, 1.0);
      Au += xu * xu.transpose();
      bu += xu * u;
      Av += yv * yv.transpose();
      bv += yv * v;
      ++valid;
    }
  }
  if (valid < 100) fail(path, "expected at least 100 valid points, got " + std::to_string(valid));
  const Eigen::Vector2d su = Au.ldlt().solve(bu), sv = Av.ldlt().solve(bv);
  Frame f;
  f.timestamp = timestamp;
  f.intrinsics.fx = su.x();
  f.intrinsics.cx = su.y();
  f.intrinsics.fy = sv.x();
  f.intrinsics.cy = sv.y();
  f.intrinsics.width = w;
  f.intrinsics.height = h;
  try {
    f.intrinsics.validate();
  } catch (const std::exception& e) {
    fail(path, std::string("the points do not fit a pinhole camera: ") + e.what());
  }
  f.depth = DepthImage(w, h);
  double worst = 0.0;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const auto& p = cloud.at(u, v);
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || p.z <= 0) continue;
      f.depth.at(u, v) = p.z;
      worst = std::max(worst, std::abs(f.intrinsics.fx * p.x / p.z + f.intrinsics.cx - u));
    }
  }
  if (worst > 0.5) {
    fail(path, "the points do not fit a pinhole camera (a point projects " + std::to_string(worst) +
                   " px from its pixel)");
  }
  return f;
}

std::vector<Frame> read_pcd_folder(const fs::path& dir) {
  if (!fs::is_directory(dir)) fail(dir, "expected a folder of .pcd files");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".pcd") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) fail(dir, "contains no .pcd files");
  std::vector<Frame> out;
  for (std::size_t i = 0; i < files.size(); ++i)
    out.push_back(read_pcd(files[i], static_cast<double>(i) / 30.0));
  return out;
}

namespace {

Frame read_entry(const TumIndex& index, std::size_t i) {
  const TumEntry& e = index.entries.at(i);
  switch (index.kind) {
    case TumIndex::Kind::kTum: {
      Frame f = depth_from_mat(cv::imread(e.file.string(), cv::IMREAD_UNCHANGED), e.file, index.K,
                               index.scale, e.timestamp);
      f.X_WC = e.X_WC;
      return f;
    }
    case TumIndex::Kind::kPcd:
      return read_pcd(e.file, e.timestamp);
    case TumIndex::Kind::kImage:
      return read_depth_image(e.file, index.K, index.scale, e.timestamp);
  }
  fail(e.file, "unknown input kind");
}

}  // namespace

struct FrameReader::Index {
  TumIndex tum;
};

FrameReader::FrameReader(const fs::path& input, const fs::path& intrinsics_xml)
    : index_(std::make_unique<Index>()) {
  TumIndex& ix = index_->tum;
  if (fs::is_directory(input)) {
    if (fs::exists(input / "depth.txt")) {
      ix = index_tum(input);
      return;
    }
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(input)) {
      if (e.path().extension() == ".pcd") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    if (files.empty()) fail(input, "contains neither depth.txt (a TUM dataset) nor .pcd files");
    ix.kind = TumIndex::Kind::kPcd;
    for (std::size_t i = 0; i < files.size(); ++i)
      ix.entries.push_back({static_cast<double>(i) / 30.0, files[i], {}});
    return;
  }
  if (!fs::exists(input)) fail(input, "no such file or folder");
  const std::string ext = input.extension().string();
  if (ext == ".pcd") {
    ix.kind = TumIndex::Kind::kPcd;
    ix.entries.push_back({0.0, input, {}});
    return;
  }
  if (ext == ".png" || ext == ".tif" || ext == ".tiff") {
    if (intrinsics_xml.empty())
      fail(input, "a depth image needs an intrinsics file (--intrinsics FILE.xml)");
    const cv::Mat probe = cv::imread(input.string(), cv::IMREAD_UNCHANGED);
    if (probe.empty()) fail(input, "cannot be decoded as an image (missing, truncated or corrupt)");
    ix.kind = TumIndex::Kind::kImage;
    ix.K = read_intrinsics_xml(intrinsics_xml, probe.cols, probe.rows, &ix.scale);
    ix.entries.push_back({0.0, input, {}});
    return;
  }
  fail(input,
       "expected a TUM dataset folder, a folder of .pcd files, a .pcd file or a 16-bit "
       ".png/.tiff depth image, got '" +
           ext + "'");
}

FrameReader::~FrameReader() = default;
FrameReader::FrameReader(FrameReader&&) noexcept = default;
FrameReader& FrameReader::operator=(FrameReader&&) noexcept = default;

std::size_t FrameReader::size() const { return index_->tum.entries.size(); }

Frame FrameReader::read(std::size_t i) const {
  if (i >= size()) {
    throw std::out_of_range("FrameReader::read: frame " + std::to_string(i) + " of " +
                            std::to_string(size()));
  }
  return read_entry(index_->tum, i);
}

const std::string& FrameReader::scene_json() const { return index_->tum.scene_json; }

std::vector<Frame> read_frames(const fs::path& input, const fs::path& intrinsics_xml) {
  const FrameReader reader(input, intrinsics_xml);
  std::vector<Frame> out;
  for (std::size_t i = 0; i < reader.size(); ++i) out.push_back(reader.read(i));
  return out;
}

}  // namespace hurdle::datasets
