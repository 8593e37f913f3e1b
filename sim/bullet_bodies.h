#pragma once
/// @file The Bullet bodies of the pod world, shared by scene settling
/// (sim/internal/settle.cc) and physics replay (validator/internal/replay_world.cc)
/// so that a replay starts from exactly the world settling left: the
/// Eigen <-> Bullet conversions, the rigid pod frame, the fabric-wall meshes and
/// the item hulls, with their margins, friction and damping.
///
/// Frames: everything is in the bin frame B (sim/pod.h). Units: metres, kg.
///
/// Ownership: each Make* function returns a BulletBody that owns the body and
/// everything it points to (shape, and for a wall the triangle mesh); none is
/// added to a world. The caller adds the body to its world with its own
/// collision filter and keeps the shape and mesh alive until the body has been
/// removed from the world and destroyed (it may release() the pointers into
/// its own ownership scheme).

#include <array>
#include <memory>

#include <BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <BulletCollision/CollisionShapes/btCollisionShape.h>
#include <BulletCollision/CollisionShapes/btTriangleMesh.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <LinearMath/btTransform.h>
#include <Eigen/Geometry>

#include "core/geometry.h"
#include "sim/pod.h"
#include "sim/scene.h"

namespace stowsim::sim {

inline constexpr double kItemMargin = 0.001;  ///< m: convex-hull margin, outside the hull
inline constexpr double kWallMargin = 0.001;  ///< m: triangle-mesh margin of the fabric walls
inline constexpr double kBackstop = 0.08;     ///< m: rigid frame behind each fabric wall
inline constexpr double kWallFriction = 0.5;  ///< fabric walls against items

btVector3 ToBullet(const Eigen::Vector3d& v);
Eigen::Vector3d ToEigen(const btVector3& v);
btTransform ToBulletPose(const Eigen::Isometry3d& X);
/// The rotation is re-normalised on the way back.
Eigen::Isometry3d ToEigenPose(const btTransform& T);

/// The collision configuration of a pod world. Bullet's default one builds
/// pools of 4,096 contact manifolds and 4,096 collision algorithms, 6.4 MB in
/// double precision with every page written, for each world: that was a
/// fresh 6.4 MB for every settling attempt and every replay. A pod world has
/// a few hundred overlapping pairs at most, and a dispatcher whose pool is
/// full takes further manifolds and algorithms from the heap, so the pool
/// sizes change where that memory comes from, not the simulation.
inline constexpr int kPodCollisionPool = 512;
btDefaultCollisionConstructionInfo PodCollisionInfo();

/// One static, axis-aligned rigid part of the pod frame, in B.
struct StaticBox {
  Eigen::Vector3d lo;  ///< minimum corner (m)
  Eigen::Vector3d hi;  ///< maximum corner (m)
  double friction = 0;
};

/// The rigid pod frame, in this order: the shelf floor (reaching 5 cm out of
/// the opening and kBackstop past the side and back walls), the lip, and
/// wall_thickness-thick backstops kBackstop behind the left, right, back and
/// top fabric walls.
std::array<StaticBox, 6> PodFrameBoxes(const PodGeometry& pod);

/// A Bullet body with the objects it refers to. Destroy `body` (after removing
/// it from its world) before `shape`, and `shape` before `mesh`.
struct BulletBody {
  std::unique_ptr<btTriangleMesh> mesh;  ///< the triangles (walls only; else null)
  std::unique_ptr<btCollisionShape> shape;
  std::unique_ptr<btRigidBody> body;
};

/// A static box body (mass 0, restitution 0) at its place in B.
BulletBody MakeStaticBox(const StaticBox& box);

/// A fabric wall in its current shape `wall_B` (vertices in B): a static BVH
/// triangle mesh with margin kWallMargin, friction kWallFriction, restitution 0,
/// identity world transform.
BulletBody MakeWallBody(const TriangleMesh& wall_B);

/// An item: the convex hull of item.mesh_I (margin kItemMargin) at pose
/// item.X_BI, with the item's mass (inertia of the hull) and friction,
/// rolling and spinning friction 0.01, restitution 0, damping 0.5 linear and
/// 0.9 angular, never deactivated, CCD above 5 mm motion (swept sphere 3 mm).
BulletBody MakeItemBody(const SceneItem& item);

}  // namespace stowsim::sim
