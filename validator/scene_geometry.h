#pragma once
/// @file The cost geometry of a simulated scene: its true meshes (DESIGN.md §6).

#include "sim/scene.h"
#include "validator/static_cost.h"

namespace stowsim::validator {

/// The settled wall surfaces, the lip and every item's mesh in the bin frame B,
/// with the pod's interior sizes. The meshes are copied; `scene` may go away.
CostGeometry CostGeometryFromScene(const sim::Scene& scene);

}  // namespace stowsim::validator
