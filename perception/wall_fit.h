#pragma once
/// @file Fabric-wall deformation correction (paper §3.1, "3D Bin Reconstruction").
///
/// Wall points are associated with the five faces of the nominal pod box by
/// their mask id and checked against the face by normal agreement and signed
/// distance to the nominal plane; then each face's nominal n x n node grid
/// (PodGeometry::NominalWall) is displaced along the face normal to fit them.
///
/// The model: the fitted wall is the nominal grid's own triangulation with a
/// displacement x_k per node along the outward normal, linear over each
/// triangle, so a wall point at in-plane position q predicts
/// d(q) = sum_k phi_k(q) x_k, phi_k the hat functions of the grid. The fit
/// minimises a robust (Huber, iteratively reweighted) sum over the face's
/// points of (d_p - d(q_p))^2 plus a membrane smoothness term
/// `smoothness * sum over grid edges (x_k - x_l)^2` and a pull toward the
/// nominal plane for weakly supported nodes; sewn border nodes stay at 0 and so
/// does every node with no accepted point within `support_radius` node
/// spacings. Unobserved parts of a wall therefore keep the nominal plane, and
/// the fit blends into it across the edge of the observed region. Fitted
/// displacements are clamped to +-max_deviation.
///
/// The association trusts the mask ids: object pixels that a segmenter labels
/// as wall and that pass the checks (e.g. an item top lying on the floor) pull
/// the fit toward them where they are all a node sees. With masks from a real
/// segmenter, clear the wall labels along object outlines first
/// (GuardWallBoundaries in perception/segmentation.h).
///
/// Frames and units: points, normals and meshes in the bin frame B
/// (DESIGN.md §3), metres. Displacements are signed along
/// PodGeometry::OutwardNormal (positive = out of the bin).

#include <array>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/option_checks.h"
#include "core/pod_geometry.h"
#include "perception/backproject.h"

namespace stowsim::perception {

struct WallFitOptions {
  /// [m] largest |signed distance| of a wall point to its face's nominal plane;
  /// points beyond it are dropped. > 0.
  double max_deviation = 0.06;
  /// Smallest cosine between a point's normal and the face's inward normal;
  /// points below it are dropped (points without a normal pass). In [-1, 1].
  /// 0.5 (60 degrees) keeps the flanks of 5 cm bulges and noisy normals, and
  /// drops the outside of the fabric where it shows above the opening.
  double min_normal_cos = 0.5;
  /// [node spacings] in-plane radius within which a node needs accepted points
  /// to count as supported at all; nodes without any stay on the nominal plane. > 0.
  double support_radius = 1.5;
  /// Effective number of points (sum of the node's hat-function values over
  /// the accepted points) from which a node counts as observed and is no
  /// longer pulled toward the nominal plane. > 0.
  double min_support = 20;
  /// Weight of the membrane term, in units of one point's squared residual;
  /// small, so that wherever points exist they decide. >= 0.
  double smoothness = 0.3;
  /// Weight of the pull toward the nominal plane of a node with no support,
  /// falling linearly to 0 at min_support. >= 0.
  double nominal_pull = 0.25;
  /// [m] Huber threshold of the robust loss. > 0.
  double huber_threshold = 0.004;
  /// Reweighting rounds after the first least-squares solve. >= 0.
  int robust_iterations = 3;
};

/// The rules the fields of `options` break (NaN fails every rule), e.g.
/// "max_deviation = -1, must be > 0"; none for valid options.
OptionChecks CheckWallFitOptions(const WallFitOptions& options);

/// The fit of one face, node k at index j * n + i as in NominalWall.
struct WallFaceFit {
  TriangleMesh mesh;                 ///< NominalWall(face, n) with displaced vertices
  std::vector<double> displacement;  ///< [m] along the outward normal, per node
  std::vector<double> support;       ///< effective points per node (see min_support)
  /// 1 for an interior node with support >= min_support (the fit there rests
  /// on its own points); border nodes are never observed.
  std::vector<uint8_t> observed;
  /// 1 for a node held on the nominal plane: a border node, or one with no
  /// accepted point within support_radius node spacings.
  std::vector<uint8_t> fixed;
  int accepted_points = 0;  ///< points that passed the association checks
  int rejected_points = 0;  ///< points with this face's id that failed them
};

/// FitWalls with the per-node details, in WallFace order.
std::array<WallFaceFit, kNumWallFaces> FitWallsDetailed(const PointCloud& cloud,
                                                        const PodGeometry& pod, int nodes = 13,
                                                        const WallFitOptions& options = {});

/// The fitted wall meshes in WallFace order, each with exactly the topology of
/// pod.NominalWall(face, nodes) so they compare node by node with simulated
/// walls. Only points whose mask id names a wall face (1..5) are wall points.
/// Throws std::invalid_argument when nodes < 2 or the options are invalid.
std::array<TriangleMesh, kNumWallFaces> FitWalls(const PointCloud& cloud, const PodGeometry& pod,
                                                 int nodes = 13,
                                                 const WallFitOptions& options = {});

}  // namespace stowsim::perception
