#pragma once
/// @file The fabric walls of a replay (validator/replay.h) as the blade meets
/// them: each settled side, top and back wall is a spring the plate presses
/// into, and items the blade pushes against a wall bulge it further. (The
/// items themselves meet the settled wall meshes as rigid contacts in
/// replay_world.h; the bottom is the rigid shelf.) Bin frame B, SI units;
/// frame S as in blade_plate.h.

#include <array>
#include <vector>

#include <Eigen/Geometry>

#include "core/pod_geometry.h"
#include "sim/scene.h"

namespace stowsim::validator::internal {

/// The rigid frame edge at the opening that the fabric of the side and top
/// walls is mounted on (m, in front of x = 0): a blade just in front of the
/// opening that moves sideways meets the wall's rim there.
constexpr double kRimDepth = 0.02;

/// A fabric wall as the blade meets it: its settled surface as the nominal
/// plane plus a normal displacement field on the nodes x nodes grid.
struct FabricWall {
  WallFace face = WallFace::kBack;
  Eigen::Vector3d p_BO;        ///< the nominal grid's corner node O (u = v = 0)
  Eigen::Vector3d du_B, dv_B;  ///< the nominal grid's edges from O along u and v
  Eigen::Vector3d n_B;         ///< the face's outward normal
  int nodes = 0;
  /// m: settled minus nominal node position along n_B, node (i, j) at j * nodes + i
  std::vector<double> displacement;
  double rim = 0;  ///< m: the surface goes on this far in front of x = 0 (its edge)

  /// Penetration (m) of point Q beyond the settled surface (negative in front
  /// of it); -inf when Q is over neither the face nor its rim. Bilinear in the
  /// node displacements.
  double Penetration(Eigen::Vector3d p_BQ) const;
};

/// The scene's settled side, top and back walls (not the bottom). A face whose
/// settled mesh is not a square grid of at least 2 x 2 nodes is left out.
std::vector<FabricWall> FabricWallsFromScene(const sim::Scene& scene);

/// The walls' push on the plate in one step.
struct WallPress {
  Eigen::Vector3d force_B = Eigen::Vector3d::Zero();   ///< N, on the plate
  Eigen::Vector3d torque_B = Eigen::Vector3d::Zero();  ///< N m, about S's origin
  /// m per face (WallFace order): the deepest sample's penetration, 0 where the
  /// plate does not touch the face
  std::array<double, kNumWallFaces> penetration{};
};

/// Each wall's spring on the plate at X_BS: force `stiffness` (N/m) times the
/// deepest penetration of the plate samples Q (`samples_S`: p_SQ, from
/// PlateSamplesInS) beyond the
/// settled surface, along the inward normal, applied at the
/// penetration-weighted centroid of the penetrating samples. Zero for a wall
/// no sample penetrates.
WallPress PressPlateIntoWalls(const std::vector<FabricWall>& walls,
                              const std::vector<Eigen::Vector3d>& samples_S,
                              const Eigen::Isometry3d& X_BS, double stiffness);

/// How far items bulge each wall: the items' normal load on the wall,
/// averaged over ~50 ms, above its load at rest (the baseline), but no more
/// than the blade presses the items with (quasi-static: this also keeps
/// contact jitter at rest out of it), over the item stiffness.
class ItemWallLoad {
 public:
  /// `dt` (s): the step the loads are sampled at.
  explicit ItemWallLoad(double dt);

  /// Feeds face f's item load (N) of one step; the first step sets the mean.
  void Update(int f, double load, bool first_step);
  /// Takes the current means as the loads at rest; until then no bulge is seen.
  void SetBaseline();
  /// m: face f's bulge when the blade pushes the items with `pushing` (N), for
  /// walls of `item_stiffness` (N/m).
  double Bulge(int f, double pushing, double item_stiffness) const;

 private:
  double rate_;  // the averaging's per-step weight
  std::array<double, kNumWallFaces> mean_{}, baseline_{};
  bool baseline_set_ = false;
};

}  // namespace stowsim::validator::internal
