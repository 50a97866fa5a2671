// A 16-bit depth image (PNG or TIFF, by its signature) with the PCL grabber's intrinsics XML:
// two parts of the input, read as `hurdle perceive IMAGE --intrinsics XML` reads them.
#include "datasets/io.hpp"
#include "tests/fuzz/fuzz_target.hpp"

HURDLE_FUZZ_TARGET(depth_image) {
  static const std::filesystem::path dir = hurdle::fuzz::scratch("depth_image");
  const auto parts = hurdle::fuzz::split_parts(data, size, 2);
  const bool png = parts[1].size() >= 4 && parts[1].substr(1, 3) == "PNG";
  const std::filesystem::path xml = dir / "intrinsics.xml";
  const std::filesystem::path image = dir / (png ? "depth.png" : "depth.tiff");
  hurdle::fuzz::write_file(xml, parts[0]);
  hurdle::fuzz::write_file(image, parts[1]);
  return hurdle::fuzz::guarded([&] { (void)hurdle::datasets::read_frames(image, xml); });
}
