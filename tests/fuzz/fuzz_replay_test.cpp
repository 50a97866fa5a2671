// The fuzz targets replayed over their committed seed corpora (tests/fuzz/corpus/<target>/)
// and over every input a fuzzer once found failing (tests/fuzz/regressions/<target>/), in the
// normal suite: a reader that crashes, trips a sanitizer or throws without a message on one of
// them fails here.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/fuzz/fuzz_target.hpp"

#define HURDLE_DECLARE(name) int hurdle_fuzz_##name(const std::uint8_t* data, std::size_t size);
HURDLE_DECLARE(scene)
HURDLE_DECLARE(mesh)
HURDLE_DECLARE(tum)
HURDLE_DECLARE(depth_image)
HURDLE_DECLARE(pcd)
HURDLE_DECLARE(robot)
HURDLE_DECLARE(detector)
#undef HURDLE_DECLARE

namespace {

namespace fs = std::filesystem;

struct Target {
  const char* name;
  int (*run)(const std::uint8_t*, std::size_t);
};

class FuzzReplay : public ::testing::TestWithParam<Target> {};

std::vector<fs::path> inputs(const fs::path& dir) {
  std::vector<fs::path> out;
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file()) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST_P(FuzzReplay, SeedsAndRegressionsGiveAResultOrAClearError) {
  const Target& t = GetParam();
  const fs::path root = fs::path(HURDLE_SOURCE_DIR) / "tests" / "fuzz";
  const std::vector<fs::path> seeds = inputs(root / "corpus" / t.name);
  ASSERT_FALSE(seeds.empty()) << "no seed corpus in " << (root / "corpus" / t.name);
  std::vector<fs::path> all = seeds;
  const std::vector<fs::path> regressions = inputs(root / "regressions" / t.name);
  all.insert(all.end(), regressions.begin(), regressions.end());
  for (const fs::path& p : all) {
    SCOPED_TRACE(p.string());
    std::ifstream in(p, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(t.run(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), 0);
  }
  // Empty and one-byte inputs too.
  const std::uint8_t zero[1] = {0};
  EXPECT_EQ(t.run(zero, 0), 0);
  EXPECT_EQ(t.run(zero, 1), 0);
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzReplay,
                         ::testing::Values(Target{"scene", hurdle_fuzz_scene},
                                           Target{"mesh", hurdle_fuzz_mesh},
                                           Target{"tum", hurdle_fuzz_tum},
                                           Target{"depth_image", hurdle_fuzz_depth_image},
                                           Target{"pcd", hurdle_fuzz_pcd},
                                           Target{"robot", hurdle_fuzz_robot},
                                           Target{"detector", hurdle_fuzz_detector}),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
