// PCD files through our reader (read_pcd), so that PCL's own failures become our errors.
#include "datasets/io.hpp"
#include "tests/fuzz/fuzz_target.hpp"

HURDLE_FUZZ_TARGET(pcd) {
  static const std::filesystem::path path = hurdle::fuzz::scratch("pcd") / "input.pcd";
  hurdle::fuzz::write_file(path, std::string_view(reinterpret_cast<const char*>(data), size));
  return hurdle::fuzz::guarded([&] { (void)hurdle::datasets::read_pcd(path); });
}
