#include "core/counter_rng.h"

#include <algorithm>
#include <cmath>

namespace stowsim {
namespace internal {
namespace {

// Marsaglia & Tsang's 256-layer constants: the base layer's edge and the area
// of every layer (the base layer's includes the tail beyond r).
constexpr double kR = 3.6541528853610088;
constexpr double kLayerArea = 0.00492867323399;

}  // namespace

ZigguratTables MakeNormalZiggurat() {
  ZigguratTables t;
  const auto pdf = [](double x) { return std::exp(-0.5 * x * x); };
  t.x[0] = kLayerArea / pdf(kR);
  t.f[0] = pdf(t.x[0]);
  t.x[1] = kR;
  t.f[1] = pdf(kR);
  for (int i = 1; i < 255; ++i) {
    // Layer i spans heights f[i]..f[i + 1] over |x| < x[i] with area kLayerArea.
    t.f[i + 1] = std::min(1.0, t.f[i] + kLayerArea / t.x[i]);
    t.x[i + 1] = std::sqrt(-2.0 * std::log(t.f[i + 1]));
  }
  t.x[256] = 0.0;
  t.f[256] = 1.0;
  return t;
}

}  // namespace internal

double CounterRng::Tail(bool negative) {
  // Marsaglia (1964): x = -ln(u1) / r, accepted when -2 ln(u2) >= x^2.
  double x, y;
  do {
    x = -std::log(UniformOpenAtZero()) / internal::kR;
    y = -std::log(UniformOpenAtZero());
  } while (2.0 * y < x * x);
  return negative ? -(internal::kR + x) : internal::kR + x;
}

}  // namespace stowsim
