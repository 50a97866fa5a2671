#pragma once

// A console reporter that also records each benchmark's time per iteration [ns] (the median
// of repetitions when there are several), for the summaries with targets and ratios that the
// benchmark binaries print after the table. A benchmark with a counter "pairs" reports per pair.

#include <benchmark/benchmark.h>

#include <map>
#include <string>
#include <vector>

namespace hurdle::bench {

class SummaryReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      const bool usable = r.run_type == Run::RT_Iteration ? !r.repetitions || r.repetitions <= 1
                                                          : r.aggregate_name == "median";
      if (!usable || r.iterations == 0) continue;
      double per = r.real_accumulated_time * 1e9 / static_cast<double>(r.iterations);
      auto pairs = r.counters.find("pairs");
      if (pairs != r.counters.end() && pairs->second.value > 0) per /= pairs->second.value;
      ns_[r.run_name.function_name] = per;
    }
  }
  /// Time per iteration (or per pair) [ns] by benchmark name; -1 if it did not run.
  double ns(const std::string& name) const {
    auto it = ns_.find(name);
    return it == ns_.end() ? -1.0 : it->second;
  }

 private:
  std::map<std::string, double> ns_;
};

}  // namespace hurdle::bench
