#pragma once
// Shared pieces of the Google Benchmark programs: every timing is repeated and
// reported as its minimum and median (DESIGN.md §8), one JSON line each.

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

namespace stowsim::bench {

/// Repeats `b` `repetitions` times and adds a "min" statistic to the aggregates.
inline benchmark::internal::Benchmark* WithMinAndMedian(benchmark::internal::Benchmark* b,
                                                        int repetitions) {
  return b->Repetitions(repetitions)
      ->ReportAggregatesOnly(true)
      ->ComputeStatistics("min", [](const std::vector<double>& v) {
        return *std::min_element(v.begin(), v.end());
      });
}

/// Calls f(run, aggregate_name) for the "min" and "median" aggregates among `runs`.
template <typename F>
void ForMinAndMedian(const std::vector<benchmark::BenchmarkReporter::Run>& runs, F f) {
  for (const auto& run : runs) {
    if (run.run_type != benchmark::BenchmarkReporter::Run::RT_Aggregate) continue;
    const std::string agg = run.aggregate_name;
    if (agg == "min" || agg == "median") f(run, agg);
  }
}

/// Takes `--family PATH` and `--scenes N` (N >= 1) out of the command line
/// into *family and *scenes; returns the other arguments, argv[0] first, for
/// benchmark::Initialize.
inline std::vector<char*> TakeFamilyAndScenes(int argc, char** argv, std::string* family,
                                              int* scenes) {
  std::vector<char*> args = {argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--family") == 0 && i + 1 < argc) {
      *family = argv[++i];
    } else if (std::strcmp(argv[i], "--scenes") == 0 && i + 1 < argc) {
      *scenes = std::max(1, std::atoi(argv[++i]));
    } else {
      args.push_back(argv[i]);
    }
  }
  return args;
}

}  // namespace stowsim::bench
