// Organized PCD files (points in the optical frame, NaN invalid) as depth frames.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include "datasets/io.hpp"
#include "datasets/io_internal.hpp"

namespace hurdle::datasets {

namespace fs = std::filesystem;
using namespace io_internal;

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
