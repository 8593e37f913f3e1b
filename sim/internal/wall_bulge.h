#pragma once
/// @file The worn-fabric bulge of one cloth wall: a smooth displacement field.
///
/// Real pods' fabric walls are stretched and sag: their rest shape is not the
/// nominal plane. A BulgeField gives that rest shape as a displacement along the
/// wall's outward normal (m; positive = out of the bin) over the wall's own
/// coordinates (u, v) in [0, 1]^2, zero on the sewn edges.

#include <vector>

#include "core/rng.h"

namespace stowsim::sim::internal {

class BulgeField {
 public:
  BulgeField() = default;
  /// One or two Gaussian bumps of amplitude in [amplitude_lo, amplitude_hi],
  /// each pointing inward with probability `inward_fraction`.
  static BulgeField Sample(Rng& rng, double amplitude_lo, double amplitude_hi,
                           double inward_fraction);

  /// Displacement at (u, v), windowed by sin(pi u) sin(pi v).
  double Displacement(double u, double v) const;
  /// Largest inward intrusion (>= 0) over the rectangle [u0, u1] x [v0, v1].
  double MaxIntrusion(double u0, double u1, double v0, double v1) const;

 private:
  struct Bump {
    double u, v, sigma, amplitude;
  };
  std::vector<Bump> bumps_;
};

}  // namespace stowsim::sim::internal
