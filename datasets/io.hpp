#pragma once

/// @file
/// Reading and writing depth datasets: the TUM RGB-D layout, organized PCD files, and 16-bit
/// depth images with an intrinsics file (such as the PCL grabber's XML).

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "datasets/frame.hpp"

namespace hurdle::datasets {

/// TUM depth PNGs store metres x 5000.
inline constexpr double kTumDepthScale = 5000.0;
/// Depth and pose timestamps associate when they differ by at most this [s] (as the TUM tools).
inline constexpr double kTumMaxTimeDifference = 0.02;

/// A dataset on disk: frames plus, for synthetic data, the scene's JSON.
struct Dataset {
  std::vector<Frame> frames;
  std::string scene_json;  ///< empty for recordings
};

/// Writes a TUM-layout dataset into `dir` (created): depth/<timestamp>.png (16-bit, metres x
/// 5000, 0 invalid; depths beyond 13.1 m become 0), depth.txt, groundtruth.txt (frames with a
/// pose), camera.json (intrinsics) and, if given, scene.json. All frames must share one
/// intrinsics. Throws std::runtime_error naming the file on failure.
void write_tum(const std::filesystem::path& dir, const Dataset& dataset);

/// Writes a TUM-layout dataset frame by frame (what write_tum() does, without holding every
/// frame in memory).
class TumWriter {
 public:
  /// Creates `dir`, depth/, depth.txt, groundtruth.txt and camera.json. Throws
  /// std::runtime_error naming the path on failure, std::invalid_argument on bad intrinsics.
  TumWriter(const std::filesystem::path& dir, const Intrinsics& K);
  ~TumWriter();
  TumWriter(const TumWriter&) = delete;
  TumWriter& operator=(const TumWriter&) = delete;
  /// Adds a frame: same intrinsics as the writer's and a later timestamp than the last.
  void add(const Frame& frame);
  /// Flushes the lists and writes scene.json if `scene_json` is not empty.
  void finish(const std::string& scene_json = "");
  int frames_written() const { return frames_; }

 private:
  struct Files;
  std::filesystem::path dir_;
  Intrinsics K_;
  std::unique_ptr<Files> files_;
  double last_timestamp_;
  int frames_ = 0;
};

/// Reads a TUM-layout dataset. Intrinsics: camera.json if present, else the TUM defaults for
/// fr1/fr2/fr3 by the folder's name, else 525/525/319.5/239.5. Poses associate by nearest
/// timestamp within 20 ms. Throws std::runtime_error naming the file and line and what was
/// expected: missing files, malformed or unordered lines, 8-bit or wrongly sized or truncated
/// PNGs, poses with NaN or a non-unit quaternion.
Dataset read_tum(const std::filesystem::path& dir);

/// Reads a PCL grabber intrinsics XML (<depth> focal_length_x/y, principal_point_x/y); width
/// and height are taken as given. Throws std::runtime_error on a missing or malformed field.
Intrinsics read_intrinsics_xml(const std::filesystem::path& path, int width, int height,
                               double* depth_scale = nullptr);

/// Reads a 16-bit single-channel depth image (PNG or TIFF) scaled by `metres_per_unit`
/// (TIFF from the PCL grabber: 0.001; TUM PNG: 1/5000). 0 is invalid. Throws
/// std::runtime_error naming the file if it is not a 16-bit single-channel image or its size
/// differs from the intrinsics.
Frame read_depth_image(const std::filesystem::path& path, const Intrinsics& K,
                       double metres_per_unit, double timestamp = 0.0);

/// Reads an organized PCD file (points in the camera optical frame, NaN invalid) as a depth
/// frame. The intrinsics are recovered exactly from the points by least squares
/// (u = fx x / z + cx, v = fy y / z + cy); throws if the cloud is not organized, has fewer
/// than 100 valid points, or the points do not fit a pinhole model.
Frame read_pcd(const std::filesystem::path& path, double timestamp = 0.0);

/// Reads every *.pcd file of a folder in name order, timestamps 0, 1/30, 2/30, ... s.
std::vector<Frame> read_pcd_folder(const std::filesystem::path& dir);

/// Frames of any supported input, read one at a time: memory does not grow with the number of
/// frames. The constructor indexes the input and checks its lists (as read_tum() does); read()
/// decodes one frame.
class FrameReader {
 public:
  /// `input`, `intrinsics_xml` as for read_frames(). Throws std::runtime_error.
  explicit FrameReader(const std::filesystem::path& input,
                       const std::filesystem::path& intrinsics_xml = {});
  ~FrameReader();
  FrameReader(FrameReader&&) noexcept;
  FrameReader& operator=(FrameReader&&) noexcept;
  std::size_t size() const;
  /// Frame i; throws std::out_of_range past the end, std::runtime_error on a bad file.
  Frame read(std::size_t i) const;
  /// The dataset's scene.json, empty for recordings.
  const std::string& scene_json() const;

 private:
  struct Index;
  std::unique_ptr<Index> index_;
};

/// Reads whatever `input` is: a TUM-layout folder (has depth.txt), a folder of PCD files, a PCD
/// file, or a 16-bit depth image (PNG/TIFF) with `intrinsics_xml` (required then) scaled by its
/// z_multiplication_factor. Throws std::runtime_error saying what was expected.
std::vector<Frame> read_frames(const std::filesystem::path& input,
                               const std::filesystem::path& intrinsics_xml = {});

}  // namespace hurdle::datasets
