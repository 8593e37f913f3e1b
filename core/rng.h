#pragma once
/// @file Seeded random numbers with results that are identical on every platform.
///
/// std::uniform_real_distribution and friends are implementation-defined, so we
/// draw from std::mt19937_64 (whose output sequence the standard fixes) and map
/// the raw 64-bit words ourselves. Every draw in stowsim goes through an Rng that
/// was constructed from an explicit seed; there is no global generator.

#include <cstdint>
#include <random>

namespace stowsim {

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}

  /// An independent stream for a named purpose: Rng(DeriveSeed(seed, kStream)).
  static uint64_t DeriveSeed(uint64_t seed, uint64_t stream);

  /// Uniform in [0, 1), 53 random bits.
  double Uniform();
  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  /// Uniform integer in [lo, hi], inclusive.
  int64_t UniformInt(int64_t lo, int64_t hi);
  /// Standard normal (Box-Muller, no cached second value so the stream stays simple).
  double Normal();
  double Normal(double mean, double stddev) { return mean + stddev * Normal(); }
  bool Bernoulli(double p) { return Uniform() < p; }
  uint64_t Next() { return engine_(); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace stowsim
