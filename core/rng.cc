#include "core/rng.h"

#include <cassert>
#include <cmath>

namespace stowsim {

uint64_t Rng::DeriveSeed(uint64_t seed, uint64_t stream) {
  // SplitMix64 finaliser over the pair, so nearby seeds give unrelated streams.
  uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double Rng::Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

int64_t Rng::UniformInt(int64_t lo, int64_t hi) {
  assert(lo <= hi);
  // In uint64_t: hi - lo overflows int64_t for ranges wider than INT64_MAX.
  const uint64_t span = static_cast<uint64_t>(hi) - static_cast<uint64_t>(lo) + 1;
  if (span == 0) return static_cast<int64_t>(engine_());  // full 64-bit range
  // Rejection sampling keeps the draw exactly uniform.
  const uint64_t limit = UINT64_MAX - UINT64_MAX % span;
  uint64_t r;
  do {
    r = engine_();
  } while (r >= limit);
  // lo + r % span <= hi, but the sum may pass through values outside int64_t;
  // wrapping unsigned addition gives the same bits without undefined behaviour.
  return static_cast<int64_t>(static_cast<uint64_t>(lo) + r % span);
}

double Rng::Normal() {
  double u1 = Uniform();
  while (u1 <= 0.0) u1 = Uniform();
  const double u2 = Uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

}  // namespace stowsim
