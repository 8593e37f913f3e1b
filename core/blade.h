#pragma once
/// @file The blade: a thin rigid plate B(P, b) (DESIGN.md §3).
///
/// In the blade frame the plate spans x in [0, b] (b = extension, tip at x = b),
/// y in [-t/2, t/2] (thickness t), z in [-h/2, h/2] (height h). A placement
/// (P, b) is the root pose X_BP in the bin frame B and the extension b >= 0.
/// "Rotation about the insertion axis" (roll) is a rotation about the blade's x.

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/geometry.h"

namespace stowsim {

/// Plate dimensions (m), from assets/blade.urdf.
struct BladeSpec {
  double height = 0.08;
  double thickness = 0.004;
  double max_extension = 0.30;
};

/// Reads the blade URDF with urdfdom: the `blade` link's collision box gives
/// thickness (y) and height (z), the `extension` joint's upper limit the
/// maximum extension. Throws InputError naming the file and element on bad input.
BladeSpec LoadBladeSpec(const std::string& urdf_path);

/// Where every enumerated, executed and extracted blade root sits (m, x in B):
/// 2 cm in front of the opening plane, so the plate crosses the lip.
constexpr double kRootX = -0.02;

/// A blade placement: root pose X_BP in B and extension b (m).
struct BladePlacement {
  Eigen::Isometry3d X_BP = Eigen::Isometry3d::Identity();
  double extension = 0;

  /// The tip centre X_BP * (b, 0, 0), in B.
  Eigen::Vector3d TipInB() const { return X_BP * Eigen::Vector3d(extension, 0, 0); }
};

/// The placement used by every strategy's enumeration: the blade points along
/// +x of B (straight into the bin) from x = root_x, at lateral position y and
/// height z, rolled by `roll` (rad) about the insertion axis.
BladePlacement StraightPlacement(double root_x, double y, double z, double roll, double extension);

/// Which of the three longitudinal profiles of the plate.
enum class BladeProfile { kTop = 0, kCentre = 1, kBottom = 2 };

/// Sample points along the three longitudinal profiles (top edge z = +h/2,
/// centre line z = 0, bottom edge z = -h/2, all at y = 0) from x = 0 to x = b
/// with spacing <= `spacing` (both ends included), in B. Ordered profile by
/// profile, each from root to tip. b = 0 gives one point per profile.
std::vector<Eigen::Vector3d> BladeSamples(const BladeSpec& spec, const BladePlacement& placement,
                                          double spacing = 0.005);

/// The plate as a closed box mesh in B (for viewing).
TriangleMesh PlateMesh(const BladeSpec& spec, const BladePlacement& placement);

/// Whether the plate intersects the axis-aligned box [lo, hi] in B (a voxel):
/// separating-axis test between the plate's oriented box and the box.
bool PlateIntersectsBox(const BladeSpec& spec, const BladePlacement& placement,
                        const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);

}  // namespace stowsim
