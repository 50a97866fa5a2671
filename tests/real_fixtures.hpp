#pragma once

// Where the real recordings are: $HURDLE_FIXTURES_DIR, else ../shared/fixtures/real beside the
// checkout; read at run time and never copied into the project. Empty if absent: tests then skip
// with a message, except in CI (environment CI=true), where an absent recording fails the test,
// so that a green CI run cannot have skipped them.

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace hurdle::test {

inline std::filesystem::path real_fixtures() {
  namespace fs = std::filesystem;
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("HURDLE_FIXTURES_DIR"); env != nullptr && *env != '\0') {
    candidates.emplace_back(env);
  }
  candidates.push_back(fs::path(HURDLE_SOURCE_DIR) / ".." / "shared" / "fixtures" / "real");
  candidates.push_back(fs::current_path() / ".." / "shared" / "fixtures" / "real");
  for (const fs::path& p : candidates) {
    if (fs::exists(p / "intrinsics.xml")) return p;
  }
  return {};
}

inline bool real_fixtures_required() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string(ci) == "true";
}

}  // namespace hurdle::test

// Returns from the test if `dir` (from real_fixtures()) is empty: a skip, or under CI a failure.
#define HURDLE_REAL_FIXTURES_OR_SKIP(dir)                                                   \
  do {                                                                                      \
    if ((dir).empty()) {                                                                    \
      if (::hurdle::test::real_fixtures_required()) {                                       \
        FAIL() << "../shared/fixtures/real is absent, and CI=true requires the real-data " \
                  "tests to run";                                                           \
      }                                                                                     \
      GTEST_SKIP() << "../shared/fixtures/real is absent: real-data test skipped";          \
    }                                                                                       \
  } while (false)
