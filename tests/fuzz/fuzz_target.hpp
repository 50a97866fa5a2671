#pragma once

/// @file
/// One fuzz target = one function `int hurdle_fuzz_<name>(const std::uint8_t*, std::size_t)`.
/// Built with HURDLE_FUZZ_MAIN (the -DHURDLE_FUZZ=ON build), HURDLE_FUZZ_TARGET also defines
/// libFuzzer's entry point; without it the same function is replayed over the committed corpus
/// and the regression inputs by the normal test suite (fuzz_replay_test.cpp).
///
/// A target passes an input to a reader and accepts exactly two outcomes: a result, or a
/// std::exception with a message (the clear error). Anything else (a crash, a sanitizer report,
/// an exception without a message, a hang) is a finding.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include <unistd.h>

namespace hurdle::fuzz {

/// Runs `f`; a std::exception must say what went wrong (a non-empty message).
template <class F>
int guarded(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    if (std::strlen(e.what()) == 0) std::abort();
    // HURDLE_FUZZ_VERBOSE=1 prints the errors (to check that the seeds are valid inputs).
    if (std::getenv("HURDLE_FUZZ_VERBOSE")) std::fprintf(stderr, "fuzz: error: %s\n", e.what());
  }
  return 0;
}

/// A scratch folder of this process, made once: /tmp/hurdle-fuzz-<pid>/<name>.
inline std::filesystem::path scratch(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("hurdle-fuzz-" + std::to_string(::getpid())) / name;
  std::filesystem::create_directories(dir);
  return dir;
}

inline void write_file(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

/// Splits an input into parts at a separator line "\n--8<--\n" (the corpora use it to give a
/// target several files); missing parts are empty.
inline std::vector<std::string_view> split_parts(const std::uint8_t* data, std::size_t size,
                                                 std::size_t parts) {
  constexpr std::string_view kSeparator = "\n--8<--\n";
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  std::vector<std::string_view> out;
  while (out.size() + 1 < parts) {
    const std::size_t at = rest.find(kSeparator);
    if (at == std::string_view::npos) break;
    out.push_back(rest.substr(0, at));
    rest.remove_prefix(at + kSeparator.size());
  }
  out.push_back(rest);
  out.resize(parts);
  return out;
}

/// Reads consecutive values out of the input (zero once it is used up).
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  template <class T>
  T take() {
    T v{};
    const std::size_t n = std::min(sizeof(T), size_ - pos_);
    std::memcpy(&v, data_ + pos_, n);
    pos_ += n;
    return v;
  }
  std::size_t left() const { return size_ - pos_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

}  // namespace hurdle::fuzz

#ifdef HURDLE_FUZZ_MAIN
#define HURDLE_FUZZ_ENTRY(name)                                                      \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) { \
    return hurdle_fuzz_##name(data, size);                                           \
  }
#else
#define HURDLE_FUZZ_ENTRY(name)
#endif

/// Defines target `name`: the body sees `data` and `size`.
#define HURDLE_FUZZ_TARGET(name)                                             \
  int hurdle_fuzz_##name(const std::uint8_t* data, std::size_t size);        \
  HURDLE_FUZZ_ENTRY(name)                                                    \
  int hurdle_fuzz_##name(const std::uint8_t* data, std::size_t size)
