#pragma once

// Shared by the readers of datasets/io.hpp (io_tum.cpp, io_image.cpp, io_pcd.cpp,
// io_reader.cpp) and included by them only: OpenCV stays out of the public headers.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "datasets/io.hpp"

namespace hurdle::datasets::io_internal {

namespace fs = std::filesystem;

[[noreturn]] void fail(const fs::path& file, const std::string& what);
[[noreturn]] void fail_line(const fs::path& file, int line, const std::string& what);

/// The non-comment lines of a text list (TUM's depth.txt, groundtruth.txt) with their numbers.
std::vector<std::pair<int, std::string>> data_lines(const fs::path& path);

/// A 16-bit single-channel image as a depth frame, `scale` metres per unit; throws naming the
/// file if it is empty (undecodable), of another type or of another size than K.
Frame depth_from_mat(const cv::Mat& m, const fs::path& path, const Intrinsics& K, double scale,
                     double timestamp);

/// Decodes a PNG or TIFF file (by its signature) with OpenCV, unchanged. Other files throw
/// naming what was expected: cv::imread tries every decoder it was built with, and some of
/// them abort the process on malformed input (Debian's OpenCV 4.6 with GDCM asserts on a
/// broken DICOM element; found by fuzzing). An empty Mat if the PNG or TIFF does not decode.
cv::Mat imread_png_or_tiff(const fs::path& path);

/// The frames of an input without their pixels (FrameReader decodes one at a time): a TUM
/// dataset's listed PNGs with their poses, a folder's or a single PCD file, or one depth image.
struct FrameIndex {
  enum class Kind { kTum, kPcd, kImage } kind = Kind::kTum;
  struct Entry {
    double timestamp = 0.0;
    fs::path file;
    std::optional<Eigen::Isometry3d> X_WC;
  };
  std::vector<Entry> entries;
  Intrinsics K;                          ///< kTum and kImage
  double scale = 1.0 / kTumDepthScale;  ///< metres per unit, kTum and kImage
  std::string scene_json;                ///< kTum: scene.json, if the dataset has one
};

/// A TUM-layout folder's index (read_tum's checks). Throws std::runtime_error.
FrameIndex index_tum(const fs::path& dir);
/// The *.pcd files of a folder in name order; throws if there are none.
std::vector<fs::path> pcd_files(const fs::path& dir);
/// Decodes entry i.
Frame read_entry(const FrameIndex& index, std::size_t i);

}  // namespace hurdle::datasets::io_internal
