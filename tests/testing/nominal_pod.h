#pragma once
/// @file Test support: the nominal pod of assets/pod.urdf (26 x 25 x 28 cm
/// interior), spelled out so that a change of PodGeometry's defaults does not
/// move the tests that measure against it.

#include "core/pod_geometry.h"

namespace stowsim::testing {

inline PodGeometry NominalPod() {
  PodGeometry pod;
  pod.width = 0.26;
  pod.height = 0.25;
  pod.depth = 0.28;
  return pod;
}

}  // namespace stowsim::testing
