// FrameReader and read_frames(): whatever input, one frame at a time.
#include <fstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include "datasets/io.hpp"
#include "datasets/io_internal.hpp"

namespace hurdle::datasets {

namespace fs = std::filesystem;
using namespace io_internal;

namespace io_internal {

[[noreturn]] void fail(const fs::path& file, const std::string& what) {
  throw std::runtime_error("'" + file.string() + "': " + what);
}
[[noreturn]] void fail_line(const fs::path& file, int line, const std::string& what) {
  throw std::runtime_error("'" + file.string() + "' line " + std::to_string(line) + ": " + what);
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

Frame read_entry(const FrameIndex& index, std::size_t i) {
  const FrameIndex::Entry& e = index.entries.at(i);
  switch (index.kind) {
    case FrameIndex::Kind::kTum: {
      Frame f = depth_from_mat(imread_png_or_tiff(e.file), e.file, index.K,
                               index.scale, e.timestamp);
      f.X_WC = e.X_WC;
      return f;
    }
    case FrameIndex::Kind::kPcd:
      return read_pcd(e.file, e.timestamp);
    case FrameIndex::Kind::kImage:
      return read_depth_image(e.file, index.K, index.scale, e.timestamp);
  }
  fail(e.file, "unknown input kind");
}

}  // namespace io_internal

struct FrameReader::Index {
  FrameIndex frames;
};

FrameReader::FrameReader(const fs::path& input, const fs::path& intrinsics_xml)
    : index_(std::make_unique<Index>()) {
  FrameIndex& ix = index_->frames;
  if (fs::is_directory(input)) {
    if (fs::exists(input / "depth.txt")) {
      ix = index_tum(input);
      return;
    }
    bool any_pcd = false;
    for (const auto& e : fs::directory_iterator(input)) any_pcd = any_pcd || e.path().extension() == ".pcd";
    if (!any_pcd) fail(input, "contains neither depth.txt (a TUM dataset) nor .pcd files");
    const std::vector<fs::path> files = pcd_files(input);
    ix.kind = FrameIndex::Kind::kPcd;
    for (std::size_t i = 0; i < files.size(); ++i)
      ix.entries.push_back({static_cast<double>(i) / 30.0, files[i], {}});
    return;
  }
  if (!fs::exists(input)) fail(input, "no such file or folder");
  const std::string ext = input.extension().string();
  if (ext == ".pcd") {
    ix.kind = FrameIndex::Kind::kPcd;
    ix.entries.push_back({0.0, input, {}});
    return;
  }
  if (ext == ".png" || ext == ".tif" || ext == ".tiff") {
    if (intrinsics_xml.empty())
      fail(input, "a depth image needs an intrinsics file (--intrinsics FILE.xml)");
    const cv::Mat probe = imread_png_or_tiff(input);
    if (probe.empty()) fail(input, "cannot be decoded as an image (missing, truncated or corrupt)");
    ix.kind = FrameIndex::Kind::kImage;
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

std::size_t FrameReader::size() const { return index_->frames.entries.size(); }

Frame FrameReader::read(std::size_t i) const {
  if (i >= size()) {
    throw std::out_of_range("FrameReader::read: frame " + std::to_string(i) + " of " +
                            std::to_string(size()));
  }
  return read_entry(index_->frames, i);
}

const std::string& FrameReader::scene_json() const { return index_->frames.scene_json; }

std::vector<Frame> read_frames(const fs::path& input, const fs::path& intrinsics_xml) {
  const FrameReader reader(input, intrinsics_xml);
  std::vector<Frame> out;
  for (std::size_t i = 0; i < reader.size(); ++i) out.push_back(reader.read(i));
  return out;
}

}  // namespace hurdle::datasets
