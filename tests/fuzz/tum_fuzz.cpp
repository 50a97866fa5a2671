// The TUM layout (read_tum): depth.txt, groundtruth.txt, camera.json and one depth PNG
// (depth/fuzz.png, which depth.txt may name), as four parts of the input.
#include "datasets/io.hpp"
#include "tests/fuzz/fuzz_target.hpp"

HURDLE_FUZZ_TARGET(tum) {
  static const std::filesystem::path dir = hurdle::fuzz::scratch("tum");
  const auto parts = hurdle::fuzz::split_parts(data, size, 4);
  std::filesystem::create_directories(dir / "depth");
  const char* names[] = {"depth.txt", "groundtruth.txt", "camera.json", "depth/fuzz.png"};
  for (int i = 0; i < 4; ++i) {
    // An empty part stands for a missing file (camera.json and groundtruth.txt are optional).
    std::filesystem::remove(dir / names[i]);
    if (!parts[i].empty()) hurdle::fuzz::write_file(dir / names[i], parts[i]);
  }
  return hurdle::fuzz::guarded([&] {
    hurdle::datasets::FrameReader reader(dir);
    // Bounded: an index may list the same image many times.
    for (std::size_t i = 0; i < std::min<std::size_t>(reader.size(), 4); ++i) (void)reader.read(i);
  });
}
