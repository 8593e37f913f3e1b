#pragma once
/// @file A counter-based random generator: draw n of a stream is a pure function of (key, n).
///
/// CounterRng is SplitMix64 (Steele, Lea & Flood, "Fast splittable pseudorandom
/// number generators", OOPSLA 2014) started at an explicit position: the state
/// after n steps is key + n * gamma, and each output is the SplitMix64 mix of
/// the state. Because the position can be set directly, every pixel of an image
/// (or any other work item) can own its own disjoint run of draws, so results
/// never depend on how the work is split over threads, and skipping the draws
/// of an item costs nothing. Stowsim's sequential generator stays stowsim::Rng
/// (core/rng.h); this one is for hot per-element loops.
///
/// Normal() uses the 256-layer ziggurat of Marsaglia & Tsang (2000) with the
/// exact tail method, so it samples the normal distribution itself (up to
/// double rounding), not an approximation of it.

#include <cmath>
#include <cstdint>

namespace stowsim {

namespace internal {

/// Ziggurat layer table: layer i covers |x| < x[i] and pdf heights f[i]..f[i+1]
/// (f = exp(-x^2 / 2), unnormalised); x[256] = 0, f[256] = 1.
struct ZigguratTables {
  double x[257];
  double f[257];
};
ZigguratTables MakeNormalZiggurat();
/// The tables, built on first use (the guard check inlines to a load and a branch).
inline const ZigguratTables& NormalZiggurat() {
  static const ZigguratTables tables = MakeNormalZiggurat();
  return tables;
}

}  // namespace internal

class CounterRng {
 public:
  /// The golden-ratio increment of SplitMix64.
  static constexpr uint64_t kGamma = 0x9E3779B97F4A7C15ULL;

  /// Draws first, first + 1, ... of the stream `key`. `key` should itself be
  /// well mixed (e.g. from Rng::DeriveSeed); streams with different keys are
  /// unrelated unless their keys differ by a small multiple of kGamma.
  CounterRng(uint64_t key, uint64_t first) : state_(key + first * kGamma) {}

  /// The SplitMix64 output mix (a bijection on 64-bit words).
  static uint64_t Mix(uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }

  uint64_t Next() {
    state_ += kGamma;
    return Mix(state_);
  }
  /// Uniform in [0, 1), 53 random bits.
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  bool Bernoulli(double p) { return Uniform() < p; }

  /// Standard normal (ziggurat). About 99 % of draws take one word, a multiply
  /// and a compare; the rest fall through to the wedge or tail tests.
  double Normal() {
    const internal::ZigguratTables& t = internal::NormalZiggurat();
    for (;;) {
      const uint64_t bits = Next();
      const int i = static_cast<int>(bits & 0xff);
      // Symmetric in [-1, 1) from the top 53 bits (disjoint from the layer bits).
      const double u = static_cast<double>(bits >> 11) * 0x1.0p-52 - 1.0;
      const double x = u * t.x[i];
      if (std::abs(x) < t.x[i + 1]) return x;
      if (i == 0) return Tail(u < 0.0);
      if (t.f[i + 1] + (t.f[i] - t.f[i + 1]) * Uniform() < std::exp(-0.5 * x * x)) return x;
    }
  }

 private:
  // A draw beyond the base layer's edge r, with the sign given.
  double Tail(bool negative);
  // Uniform in (0, 1], for logarithms.
  double UniformOpenAtZero() { return static_cast<double>((Next() >> 11) + 1) * 0x1.0p-53; }

  uint64_t state_;
};

}  // namespace stowsim
