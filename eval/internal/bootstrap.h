#pragma once
/// @file Percentile bootstrap over scenes, and the quantile every calibration
/// statistic uses (eval/calibration.h).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "eval/evaluation.h"

namespace stowsim::eval::internal {

/// The q-quantile (q in [0, 1]) of `values` by linear interpolation between
/// order statistics (Hyndman and Fan type 7, numpy's default): with the values
/// sorted, position h = (n − 1)·q, result x[⌊h⌋] + (h − ⌊h⌋)·(x[⌊h⌋+1] − x[⌊h⌋]).
/// NaN for no value. Takes the values by copy (it sorts them).
double Quantile(std::vector<double> values, double q);

/// A two-sided interval; both NaN where there is none (eval/evaluation.h).
using stowsim::eval::Interval;

/// The 95 % percentile bootstrap interval of every statistic that
/// `statistics` computes from a sample: `resamples` times, draw n indices in
/// [0, n) with replacement and evaluate `statistics` on them (it returns the
/// same number of values each time); interval i is then the 2.5 % and 97.5 %
/// Quantile of the resampled values of statistic i, NaN ones (a resample in
/// which the statistic is undefined, e.g. no scene of a strategy) left out.
/// Resample r draws from Rng(Rng::DeriveSeed(seed, r)), so the intervals
/// depend on `seed` and not on `threads`. With n = 0 or resamples = 0, or for
/// a statistic NaN in every resample, the interval is NaN.
std::vector<Interval> BootstrapIntervals(
    size_t n, int resamples, uint64_t seed, int threads,
    const std::function<std::vector<double>(const std::vector<size_t>& sample)>& statistics);

}  // namespace stowsim::eval::internal
