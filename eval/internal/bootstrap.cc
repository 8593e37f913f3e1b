#include "eval/internal/bootstrap.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/parallel.h"
#include "core/rng.h"

namespace stowsim::eval::internal {

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double h = static_cast<double>(values.size() - 1) * q;
  const size_t lo = static_cast<size_t>(std::floor(h));
  if (lo + 1 >= values.size()) return values.back();
  return values[lo] + (h - static_cast<double>(lo)) * (values[lo + 1] - values[lo]);
}

std::vector<Interval> BootstrapIntervals(
    size_t n, int resamples, uint64_t seed, int threads,
    const std::function<std::vector<double>(const std::vector<size_t>& sample)>& statistics) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (n == 0 || resamples <= 0) {
    const size_t cells = statistics(std::vector<size_t>()).size();
    return std::vector<Interval>(cells, Interval{nan, nan});
  }
  std::vector<std::vector<double>> values(static_cast<size_t>(resamples));
  ParallelFor(values.size(), threads, [&](size_t r, int /*worker*/) {
    Rng rng(Rng::DeriveSeed(seed, r));
    std::vector<size_t> sample(n);
    for (size_t& i : sample)
      i = static_cast<size_t>(rng.UniformInt(0, static_cast<int64_t>(n) - 1));
    values[r] = statistics(sample);
  });
  const size_t cells = values[0].size();
  std::vector<Interval> out(cells, Interval{nan, nan});
  for (size_t c = 0; c < cells; ++c) {
    std::vector<double> v;
    v.reserve(values.size());
    for (const std::vector<double>& r : values) {
      if (!std::isnan(r.at(c))) v.push_back(r[c]);
    }
    if (v.empty()) continue;
    out[c] = {Quantile(v, 0.025), Quantile(v, 0.975)};
  }
  return out;
}

}  // namespace stowsim::eval::internal
