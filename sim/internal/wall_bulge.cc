#include "sim/internal/wall_bulge.h"

#include <algorithm>
#include <cmath>

namespace stowsim::sim::internal {

BulgeField BulgeField::Sample(Rng& rng, double amplitude_lo, double amplitude_hi,
                              double inward_fraction) {
  BulgeField field;
  const int count = static_cast<int>(rng.UniformInt(1, 2));
  for (int k = 0; k < count; ++k) {
    Bump b;
    b.u = rng.Uniform(0.3, 0.7);
    b.v = rng.Uniform(0.3, 0.7);
    b.sigma = rng.Uniform(0.18, 0.32);
    b.amplitude = rng.Uniform(amplitude_lo, amplitude_hi) / count;
    if (rng.Bernoulli(inward_fraction)) b.amplitude = -b.amplitude;
    field.bumps_.push_back(b);
  }
  return field;
}

double BulgeField::Displacement(double u, double v) const {
  double d = 0;
  for (const Bump& b : bumps_) {
    const double r2 = (u - b.u) * (u - b.u) + (v - b.v) * (v - b.v);
    d += b.amplitude * std::exp(-r2 / (2 * b.sigma * b.sigma));
  }
  // Divide by the window's peak for a centred bump so `amplitude` is the bulge depth.
  return d * std::sin(M_PI * std::clamp(u, 0.0, 1.0)) * std::sin(M_PI * std::clamp(v, 0.0, 1.0));
}

double BulgeField::MaxIntrusion(double u0, double u1, double v0, double v1) const {
  constexpr int kSamples = 12;
  double worst = 0;
  for (int i = 0; i <= kSamples; ++i) {
    for (int j = 0; j <= kSamples; ++j) {
      const double u = u0 + (u1 - u0) * i / kSamples;
      const double v = v0 + (v1 - v0) * j / kSamples;
      worst = std::max(worst, -Displacement(u, v));
    }
  }
  return worst;
}

}  // namespace stowsim::sim::internal
