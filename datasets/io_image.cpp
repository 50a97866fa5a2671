// 16-bit depth images (PNG, TIFF) with the PCL grabber's intrinsics XML.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "datasets/io.hpp"
#include "datasets/io_internal.hpp"

namespace hurdle::datasets {

namespace fs = std::filesystem;
using namespace io_internal;

namespace {

std::string cv_type_name(int type) {
  const int depth = CV_MAT_DEPTH(type);
  const char* names[] = {"8-bit unsigned", "8-bit signed", "16-bit unsigned", "16-bit signed",
                         "32-bit signed",  "32-bit float", "64-bit float",    "16-bit float"};
  return std::string(depth >= 0 && depth < 8 ? names[depth] : "unknown") + " " +
         std::to_string(CV_MAT_CN(type)) + "-channel";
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

}  // namespace

namespace io_internal {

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

}  // namespace io_internal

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

namespace io_internal {

cv::Mat imread_png_or_tiff(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(path, "cannot be opened");
  unsigned char head[8] = {};
  f.read(reinterpret_cast<char*>(head), sizeof head);
  const std::streamsize n = f.gcount();
  static constexpr unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  const bool png = n == 8 && std::equal(head, head + 8, kPng);
  const bool tiff = n >= 4 && ((head[0] == 'I' && head[1] == 'I' && head[2] == 42 && head[3] == 0) ||
                               (head[0] == 'M' && head[1] == 'M' && head[2] == 0 && head[3] == 42));
  if (!png && !tiff) {
    char hex[40] = "";
    for (std::streamsize i = 0; i < std::min<std::streamsize>(n, 4); ++i)
      std::snprintf(hex + 3 * i, 4, "%02x ", head[i]);
    fail(path, std::string("expected a PNG or TIFF image (by its signature), got a file of ") +
                   (n == 0 ? "no bytes" : "bytes starting " + std::string(hex)));
  }
  return cv::imread(path.string(), cv::IMREAD_UNCHANGED);
}

}  // namespace io_internal

Frame read_depth_image(const fs::path& path, const Intrinsics& K, double metres_per_unit,
                       double timestamp) {
  K.validate();
  if (!(metres_per_unit > 0) || !std::isfinite(metres_per_unit)) {
    fail(path, "metres per unit must be finite and > 0, got " + std::to_string(metres_per_unit));
  }
  if (!fs::exists(path)) fail(path, "no such file");
  return depth_from_mat(imread_png_or_tiff(path), path, K, metres_per_unit,
                        timestamp);
}

}  // namespace hurdle::datasets
