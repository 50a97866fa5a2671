// OBJ and ASCII PLY meshes (read_mesh): the first byte picks the format, the rest is the file.
#include "datasets/scene.hpp"
#include "tests/fuzz/fuzz_target.hpp"

HURDLE_FUZZ_TARGET(mesh) {
  if (size == 0) return 0;
  static const std::filesystem::path dir = hurdle::fuzz::scratch("mesh");
  const std::filesystem::path path = dir / ((data[0] & 1) ? "input.ply" : "input.obj");
  hurdle::fuzz::write_file(path, std::string_view(reinterpret_cast<const char*>(data + 1), size - 1));
  return hurdle::fuzz::guarded([&] { (void)hurdle::datasets::read_mesh(path); });
}
