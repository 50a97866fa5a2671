#pragma once

// Where the real recordings are: ../shared/fixtures/real beside the checkout, read at run time
// and never copied into the project. Empty if absent (tests then skip with a message).

#include <filesystem>

namespace hurdle::test {

inline std::filesystem::path real_fixtures() {
  namespace fs = std::filesystem;
  for (fs::path p : {fs::path(HURDLE_SOURCE_DIR) / ".." / "shared" / "fixtures" / "real",
                     fs::current_path() / ".." / "shared" / "fixtures" / "real"}) {
    if (fs::exists(p / "intrinsics.xml")) return p;
  }
  return {};
}

}  // namespace hurdle::test
