#pragma once
/// @file The pod's interior box, its wall faces and the instance-mask ids, shared
/// by simulation and perception.
///
/// Bin frame B (DESIGN.md §3): x into the bin, y left, z up, origin at the
/// centre of the bottom edge of the opening. Interior: x in [0, depth],
/// y in [-width/2, width/2], z in [0, height]. The lip is a stiff band in front
/// of the opening plane: x in [-lip_thickness, 0], z in [0, lip_height].
///
/// Tested where it is used: tests/validator/trajectory_test.cc,
/// tests/perception/segmentation_test.cc and wall_fit_test.cc (nominal walls, faces, mask ids).

#include "core/enum_names.h"
#include "core/geometry.h"

namespace stowsim {

/// The five wall faces, in the order used everywhere (mask ids 1..5).
enum class WallFace { kLeft = 0, kRight = 1, kTop = 2, kBottom = 3, kBack = 4 };
constexpr int kNumWallFaces = 5;
/// Their names (scene.json's wall keys): Name(face), Parse<WallFace> (core/enum_names.h).
inline constexpr EnumName<WallFace> kWallFaceNames[] = {{WallFace::kLeft, "left"},
                                                        {WallFace::kRight, "right"},
                                                        {WallFace::kTop, "top"},
                                                        {WallFace::kBottom, "bottom"},
                                                        {WallFace::kBack, "back"}};
constexpr const auto& EnumNames(WallFace) { return kWallFaceNames; }

/// Instance-mask ids (mask.png): 0 background, 1..5 wall faces in WallFace
/// order, 6 the lip, kFirstItemId + i for item i.
constexpr int kMaskBackground = 0;
constexpr int kMaskLip = 6;
constexpr int kFirstItemId = 10;
inline int WallMaskId(WallFace face) { return 1 + static_cast<int>(face); }

/// A pod instance: interior sizes, wall thickness and lip.
struct PodGeometry {
  double width = 0.26;
  double height = 0.25;
  double depth = 0.28;
  double wall_thickness = 0.004;
  double lip_height = 0.035;
  double lip_thickness = 0.006;

  double InteriorVolume() const { return width * height * depth; }
  /// Outward unit normal of a face's nominal plane (pointing out of the bin).
  static Eigen::Vector3d OutwardNormal(WallFace face);
  /// The nominal (undeformed) plane of a face as a grid of n x n nodes, triangles
  /// facing into the bin.
  TriangleMesh NominalWall(WallFace face, int n) const;
  /// The lip band as a closed box mesh.
  TriangleMesh LipMesh() const;
};

}  // namespace stowsim
