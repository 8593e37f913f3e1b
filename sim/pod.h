#pragma once
/// @file The fabric pod: its description (assets/pod.urdf) and a sampled instance.
///
/// Bin frame B (DESIGN.md §3): x into the bin, y left, z up, origin at the
/// centre of the bottom edge of the opening. Interior: x in [0, depth],
/// y in [-width/2, width/2], z in [0, height]. The lip is a stiff band in front
/// of the opening plane: x in [-lip_thickness, 0], z in [0, lip_height].

#include <array>
#include <string>

#include "core/geometry.h"
#include "core/pod_geometry.h"

namespace stowsim::sim {

/// What assets/pod.urdf says about the pod.
struct PodDescription {
  double nominal_width = 0.26;
  double nominal_height = 0.25;
  double nominal_depth = 0.28;
  double wall_thickness = 0.004;
  double lip_height = 0.035;
  double lip_thickness = 0.006;
};

/// Reads the pod URDF with urdfdom: the interior from the wall links' inner
/// faces, the lip from the `lip` link. Throws InputError naming the file and
/// the link when a link is missing or is not a box.
PodDescription LoadPodDescription(const std::string& urdf_path);

}  // namespace stowsim::sim
