#include "tools/cli_util.hpp"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "pipeline/evaluation.hpp"

namespace hurdle::tools {

namespace {
bool bar_open = false;  // a progress bar's line waits for its end
}  // namespace

void progress_bar_of(double done, double total, const char* unit, int decimals, bool end_at_total) {
  const int width = 40;
  const double fraction = total > 0.0 ? std::clamp(done / total, 0.0, 1.0) : 1.0;
  const int filled = static_cast<int>(width * fraction);
  std::fprintf(stderr, "\r[%.*s%*s] %.*f/%.*f %s", filled,
               "========================================", width - filled, "", decimals, done,
               decimals, total, unit);
  bar_open = !(end_at_total && done >= total);
  if (!bar_open) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

void progress_bar_end() {
  if (bar_open) std::fprintf(stderr, "\n");
  bar_open = false;
}

void progress_bar(int done, int total) { progress_bar_of(done, total, "frames"); }

std::pair<int, int> parse_shard(const std::string& s) {
  const auto slash = s.find('/');
  try {
    if (slash != std::string::npos) {
      std::size_t a = 0, b = 0;
      const int k = std::stoi(s.substr(0, slash), &a);
      const int n = std::stoi(s.substr(slash + 1), &b);
      if (a == slash && b == s.size() - slash - 1 && n >= 1 && k >= 0 && k < n) return {k, n};
    }
  } catch (const std::exception&) {
  }
  throw std::invalid_argument("eval: --shard '" + s + "': expected K/N with 0 <= K < N, e.g. 0/4");
}

unsigned parse_seed(const std::string& digits, const std::string& name) {
  if (digits.empty() || digits.size() > 9 ||
      digits.find_first_not_of("0123456789") != std::string::npos) {
    throw std::invalid_argument("scene '" + name +
                                "': expected eval:SEED with a non-negative "
                                "integer seed");
  }
  return static_cast<unsigned>(std::stoul(digits));
}

datasets::Scene scene_of(const std::string& name) {
  return name.rfind("eval:", 0) == 0 ? pipeline::evaluation_scene(parse_seed(name.substr(5), name))
                                     : datasets::load_scene(name);
}

void run_command(const std::function<int()>& body) {
  int code = 1;
  try {
    code = body();
  } catch (const std::exception& e) {
    std::cerr << "hurdle: " << e.what() << "\n";
    code = 1;
  }
  throw CLI::RuntimeError(code);
}

}  // namespace hurdle::tools
