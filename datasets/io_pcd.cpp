// Organized PCD files (points in the optical frame, NaN invalid) as depth frames.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <pcl/common/io.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include "datasets/io.hpp"
#include "datasets/io_internal.hpp"

namespace hurdle::datasets {

namespace fs = std::filesystem;
using namespace io_internal;

namespace {

// PCL's readHeader sizes its buffer from WIDTH x HEIGHT x the point's bytes before it reads a
// point (found by fuzzing: a header announcing 13 TB). The header's counts are checked first:
// at most kMaxPoints points and kMaxBytes of point data.
constexpr unsigned long long kMaxPoints = 1ull << 24;  // 4096 x 4096
constexpr unsigned long long kMaxBytes = 1ull << 30;

void check_header_counts(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(path, "cannot be opened");
  unsigned long long width = 1, height = 1, points = 0, step = 0;
  std::vector<unsigned long long> sizes, counts;
  std::string line;
  auto number = [&](const std::string& key, const std::string& text) {
    errno = 0;
    char* end = nullptr;
    const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
    if (text.empty() || text[0] == '-' || text[0] == '+' || errno == ERANGE ||
        end != text.c_str() + text.size()) {
      fail(path, "the PCD header's " + key + " is not a count: '" + text.substr(0, 40) + "'");
    }
    return v;
  };
  // As PCL reads it: line by line, past the DATA line too, while lines start with a header key
  // (found by fuzzing: binary data holding a second header, "POINTS 768243299", made PCL ask
  // for 9.2 GB); empty and comment lines are skipped.
  static const char* const kKeys[] = {"VERSION", "FIELDS", "COLUMNS", "SIZE",   "TYPE", "COUNT",
                                      "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
  auto step_now = [&] {
    unsigned long long st = 0;
    for (std::size_t i = 0; i < sizes.size(); ++i) {
      const unsigned long long c = i < counts.size() ? counts[i] : 1;
      if (sizes[i] > 8 || c > kMaxPoints) fail(path, "the PCD header's SIZE or COUNT is too large");
      st += sizes[i] * c;
    }
    return st;
  };
  std::size_t read = 0;
  while (std::getline(f, line)) {
    read += line.size() + 1;
    if (read > 65536) fail(path, "the PCD header is longer than 64 KiB");
    if (line.empty()) continue;
    if (line[0] == ' ' || line[0] == '\t' || line[0] == '\r') break;  // PCL's key is then ""
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key[0] == '#') continue;
    const char* const* known = std::find_if(std::begin(kKeys), std::end(kKeys),
                                            [&](const char* k) { return key.rfind(k, 0) == 0; });
    if (known == std::end(kKeys)) break;
    const std::string name = *known;
    std::vector<std::string> values;
    for (std::string w; words >> w;) values.push_back(w);
    const std::string first = values.empty() ? std::string() : values[0];
    if (name == "WIDTH") width = std::max(width, number(name, first));
    if (name == "HEIGHT") height = std::max(height, number(name, first));
    if (name == "POINTS") points = std::max(points, number(name, first));
    if (name == "SIZE" || name == "COUNT") {
      std::vector<unsigned long long>& into = name == "SIZE" ? sizes : counts;
      into.clear();
      for (const std::string& v : values) into.push_back(number(name, v));
      step = std::max(step, step_now());
    }
  }
  const bool too_many = (height != 0 && width > kMaxPoints / height) || points > kMaxPoints;
  if (too_many || (step != 0 && std::max(width * height, points) > kMaxBytes / step)) {
    fail(path, "the PCD header announces " + std::to_string(width) + "x" +
                   std::to_string(height) + " points (POINTS " + std::to_string(points) +
                   ") of " + std::to_string(step) + " bytes: at most " +
                   std::to_string(kMaxPoints) + " points and " + std::to_string(kMaxBytes) +
                   " bytes are read");
  }
}

}  // namespace

Frame read_pcd(const fs::path& path, double timestamp) {
  if (!fs::exists(path)) fail(path, "no such file");
  check_header_counts(path);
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
    // PCL's conversion copies x, y and z as floats at their offsets, and runs of fields that
    // follow each other as one block, trusting SIZE, TYPE and COUNT: a field declared smaller
    // than its type, or reaching past the point, reads beyond the buffer (found by fuzzing:
    // "SIZE 2 4 4" with "TYPE F F F").
    int x = 0, y = 0, z = 0;
    for (const auto& f : header.fields) {
      const int size = pcl::getFieldSize(f.datatype);
      const std::string field = "field '" + f.name + "'";
      if (size == 0 || f.count == 0) {
        fail(path, "the PCD header's " + field + " has no valid TYPE and SIZE (expected e.g. " +
                       "TYPE F with SIZE 4) or a COUNT of 0");
      }
      if (static_cast<std::uint64_t>(f.offset) + static_cast<std::uint64_t>(size) * f.count >
          header.point_step) {
        fail(path, "the PCD header's " + field + " reaches past the point's " +
                       std::to_string(header.point_step) + " bytes");
      }
      if (f.name == "x" || f.name == "y" || f.name == "z") {
        if (f.datatype != pcl::PCLPointField::FLOAT32 || f.count != 1) {
          fail(path, "expected " + field + " as one 4-byte float (TYPE F, SIZE 4, COUNT 1), got " +
                         "a " + std::to_string(size) + "-byte field of type " +
                         std::to_string(static_cast<int>(f.datatype)) + " with COUNT " +
                         std::to_string(f.count));
        }
        ++(f.name == "x" ? x : f.name == "y" ? y : z);
      }
    }
    if (x != 1 || y != 1 || z != 1) {
      fail(path, "expected the fields x, y and z once each in the PCD header, got x " +
                     std::to_string(x) + ", y " + std::to_string(y) + ", z " + std::to_string(z) +
                     " times");
    }
    const std::uint64_t points = static_cast<std::uint64_t>(header.width) * header.height;
    if (points == 0) {
      fail(path, "the PCD header announces no points (" + std::to_string(header.width) + "x" +
                     std::to_string(header.height) + ")");
    }
    // PCL sizes the data when it reaches DATA but reads header keys past that line while lines
    // start with one: a second FIELDS line there widens the point beyond the data, and the
    // conversion reads past it (found by fuzzing: 4 fields more after "DATA binary").
    if (header.data.size() != points * header.point_step ||
        header.row_step != static_cast<std::uint64_t>(header.width) * header.point_step) {
      fail(path, "the PCD header is inconsistent: expected " + std::to_string(points) +
                     " points of " + std::to_string(header.point_step) + " bytes (" +
                     std::to_string(points * header.point_step) + "), the data has room for " +
                     std::to_string(header.data.size()) +
                     " bytes (header keys after the DATA line?)");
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

namespace io_internal {

std::vector<fs::path> pcd_files(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".pcd") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) fail(dir, "contains no .pcd files");
  return files;
}

}  // namespace io_internal

std::vector<Frame> read_pcd_folder(const fs::path& dir) {
  if (!fs::is_directory(dir)) fail(dir, "expected a folder of .pcd files");
  const std::vector<fs::path> files = pcd_files(dir);
  std::vector<Frame> out;
  for (std::size_t i = 0; i < files.size(); ++i)
    out.push_back(read_pcd(files[i], static_cast<double>(i) / 30.0));
  return out;
}

}  // namespace hurdle::datasets
