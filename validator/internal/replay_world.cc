#include "validator/internal/replay_world.h"

#include <algorithm>

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <btBulletDynamicsCommon.h>

#include "sim/bullet_bodies.h"

namespace stowsim::validator::internal {
namespace {

// The pod frame, the fabric walls and the items come from sim/bullet_bodies.h,
// as in settling, so that items start at rest exactly where settling left them.
using sim::ToBullet;
using sim::ToBulletPose;
using sim::ToEigen;
using sim::ToEigenPose;

constexpr double kBladeMargin = 0.0005;
constexpr double kBladeFriction = 0.3;  // steel sheet on cardboard and film
constexpr double kTouch = 0.0005;       // m: a contact point this close wakes a frozen item

// Collision groups: the blade meets the fabric walls through the compliant
// model in replay.cc, not as rigid contacts.
constexpr int kGroupDefault = btBroadphaseProxy::DefaultFilter;
constexpr int kGroupWall = 1 << 6;
constexpr int kGroupBlade = 1 << 7;
constexpr int kAll = -1;

}  // namespace

struct ReplayWorld::Impl {
  btDefaultCollisionConfiguration collision_config{sim::PodCollisionInfo()};
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &collision_config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btTriangleMesh>> meshes;
  std::vector<std::unique_ptr<btRigidBody>> bodies;
  std::vector<btRigidBody*> items;
  std::array<btRigidBody*, kNumWallFaces> walls{};
  btRigidBody* blade = nullptr;
  std::vector<bool> frozen;  // empty until FreezeItems
  std::vector<btTransform> frozen_pose;

  ~Impl() {
    for (auto& b : bodies) world.removeRigidBody(b.get());
  }

  /// Takes ownership of a built body and its shapes; adding it to the world is
  /// the caller's (with its collision groups).
  btRigidBody* Keep(sim::BulletBody built) {
    btRigidBody* raw = built.body.get();
    if (built.mesh) meshes.push_back(std::move(built.mesh));
    shapes.push_back(std::move(built.shape));
    bodies.push_back(std::move(built.body));
    return raw;
  }
};

ReplayWorld::ReplayWorld(const sim::Scene& scene, const BladeSpec& blade, double blade_mass,
                         const Eigen::Isometry3d& X_BS)
    : impl_(std::make_unique<Impl>()) {
  Impl& w = *impl_;
  w.world.setGravity(btVector3(0, 0, -9.81));
  w.world.getSolverInfo().m_numIterations = 12;

  // The rigid pod frame, as in settling: shelf floor, lip, backstops.
  for (const sim::StaticBox& box : sim::PodFrameBoxes(scene.pod)) {
    w.world.addRigidBody(w.Keep(sim::MakeStaticBox(box)), kGroupDefault, kAll);
  }

  // Fabric walls in their settled shape: static meshes for the items.
  for (int f = 0; f < kNumWallFaces; ++f) {
    if (static_cast<WallFace>(f) == WallFace::kBottom) continue;
    btRigidBody* body = w.Keep(sim::MakeWallBody(scene.walls[f]));
    w.world.addRigidBody(body, kGroupWall, kAll & ~kGroupBlade);
    w.walls[f] = body;
  }

  // Items at their settled poses, built like settling builds them.
  for (const sim::SceneItem& item : scene.items) {
    btRigidBody* body = w.Keep(sim::MakeItemBody(item));
    w.world.addRigidBody(body, kGroupDefault, kAll);
    w.items.push_back(body);
  }

  // The blade: a full-length plate box that slides along its own x as the
  // extension changes (replay.cc), gravity-compensated by the robot.
  const double length = blade.max_extension;
  auto box =
      std::make_unique<btBoxShape>(btVector3(length / 2, blade.thickness / 2, blade.height / 2));
  box->setMargin(kBladeMargin);
  btVector3 inertia(0, 0, 0);
  box->calculateLocalInertia(blade_mass, inertia);
  btRigidBody::btRigidBodyConstructionInfo info(blade_mass, nullptr, box.get(), inertia);
  info.m_friction = kBladeFriction;
  info.m_restitution = 0;
  auto body = std::make_unique<btRigidBody>(info);
  w.blade = body.get();
  w.shapes.push_back(std::move(box));
  w.bodies.push_back(std::move(body));
  w.blade->setWorldTransform(ToBulletPose(X_BS));
  w.blade->setFlags(w.blade->getFlags() | BT_DISABLE_WORLD_GRAVITY);
  w.blade->setActivationState(DISABLE_DEACTIVATION);
  w.world.addRigidBody(w.blade, kGroupBlade, kAll & ~kGroupWall);
  w.blade->setGravity(btVector3(0, 0, 0));
}

ReplayWorld::~ReplayWorld() = default;

int ReplayWorld::num_items() const { return static_cast<int>(impl_->items.size()); }
Eigen::Isometry3d ReplayWorld::ItemPose(int i) const {
  return ToEigenPose(impl_->items[i]->getWorldTransform());
}
double ReplayWorld::ItemRadius(int i) const {
  btVector3 centre;
  btScalar radius = 0;
  impl_->items[i]->getCollisionShape()->getBoundingSphere(centre, radius);
  return radius;
}

void ReplayWorld::FreezeItems() {
  Impl& w = *impl_;
  w.frozen.assign(w.items.size(), true);
  w.frozen_pose.clear();
  for (btRigidBody* item : w.items) {
    w.frozen_pose.push_back(item->getWorldTransform());
    item->setLinearVelocity(btVector3(0, 0, 0));
    item->setAngularVelocity(btVector3(0, 0, 0));
  }
}

bool ReplayWorld::ItemFrozen(int i) const { return !impl_->frozen.empty() && impl_->frozen[i]; }

Eigen::Isometry3d ReplayWorld::BladePose() const {
  return ToEigenPose(impl_->blade->getWorldTransform());
}
Eigen::Vector3d ReplayWorld::BladeVelocity() const {
  return ToEigen(impl_->blade->getLinearVelocity());
}
Eigen::Vector3d ReplayWorld::BladeAngularVelocity() const {
  return ToEigen(impl_->blade->getAngularVelocity());
}
Eigen::Matrix3d ReplayWorld::BladeInertia() const {
  const btVector3 inv = impl_->blade->getInvInertiaDiagLocal();
  const Eigen::Matrix3d R = BladePose().rotation();
  const Eigen::Vector3d I(1 / inv.x(), 1 / inv.y(), 1 / inv.z());
  return R * I.asDiagonal() * R.transpose();
}
double ReplayWorld::blade_mass() const { return 1.0 / impl_->blade->getInvMass(); }

void ReplayWorld::ApplyToBlade(const Eigen::Vector3d& force, const Eigen::Vector3d& torque) {
  impl_->blade->applyCentralForce(ToBullet(force));
  impl_->blade->applyTorque(ToBullet(torque));
}

StepContacts ReplayWorld::Step(double dt) {
  Impl& w = *impl_;
  // Frozen items enter the step asleep: Bullet then skips their pairs with
  // static bodies and with each other (most of a step's collision work) and
  // still tests them against the blade and moving items.
  for (size_t i = 0; i < w.frozen.size(); ++i) {
    w.items[i]->forceActivationState(w.frozen[i] ? ISLAND_SLEEPING : DISABLE_DEACTIVATION);
  }
  w.world.stepSimulation(dt, 1, dt);
  StepContacts out;
  out.blade_on_item.assign(w.items.size(), 0.0);
  const auto item_index = [&](const btCollisionObject* obj) -> int {
    for (size_t i = 0; i < w.items.size(); ++i)
      if (w.items[i] == obj) return static_cast<int>(i);
    return -1;
  };
  std::vector<bool> wake(w.frozen.size(), false);
  for (int m = 0; m < w.dispatcher.getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = w.dispatcher.getManifoldByIndexInternal(m);
    const btCollisionObject* a = manifold->getBody0();
    const btCollisionObject* b = manifold->getBody1();
    const int ia = item_index(a), ib = item_index(b);
    if (!w.frozen.empty()) {
      // A frozen item touched by the blade or a moving item moves from now on.
      const bool a_moves = a == w.blade || (ia >= 0 && !w.frozen[ia]);
      const bool b_moves = b == w.blade || (ib >= 0 && !w.frozen[ib]);
      bool touching = false;
      for (int c = 0; c < manifold->getNumContacts() && !touching; ++c)
        touching = manifold->getContactPoint(c).getDistance() <= kTouch;
      if (touching && a_moves && ib >= 0 && w.frozen[ib]) wake[ib] = true;
      if (touching && b_moves && ia >= 0 && w.frozen[ia]) wake[ia] = true;
    }
    // Force on body A of the manifold: +impulse along the normal on B and the
    // friction directions (Bullet's convention); body B gets the opposite.
    btVector3 on_a(0, 0, 0);
    double normal_sum = 0;
    for (int c = 0; c < manifold->getNumContacts(); ++c) {
      const btManifoldPoint& pt = manifold->getContactPoint(c);
      on_a += pt.m_normalWorldOnB * pt.getAppliedImpulse() +
              pt.m_lateralFrictionDir1 * pt.m_appliedImpulseLateral1 +
              pt.m_lateralFrictionDir2 * pt.m_appliedImpulseLateral2;
      normal_sum += pt.getAppliedImpulse();
    }
    if (normal_sum == 0) continue;
    const Eigen::Vector3d force_a = ToEigen(on_a) / dt;
    if (a == w.blade || b == w.blade) {
      const Eigen::Vector3d on_blade = a == w.blade ? force_a : Eigen::Vector3d(-force_a);
      out.blade_force += on_blade;
      const int item = a == w.blade ? ib : ia;
      if (item >= 0) out.blade_on_item[item] += on_blade.norm();
      continue;
    }
    for (int f = 0; f < kNumWallFaces; ++f) {
      if (w.walls[f] == nullptr || (a != w.walls[f] && b != w.walls[f])) continue;
      out.item_on_wall[f] += normal_sum / dt;
    }
  }
  for (size_t i = 0; i < w.frozen.size(); ++i) {
    if (wake[i]) w.frozen[i] = false;
    if (!w.frozen[i]) continue;
    btRigidBody* item = w.items[i];
    item->setWorldTransform(w.frozen_pose[i]);
    item->setInterpolationWorldTransform(w.frozen_pose[i]);
    item->setLinearVelocity(btVector3(0, 0, 0));
    item->setAngularVelocity(btVector3(0, 0, 0));
    item->setInterpolationLinearVelocity(btVector3(0, 0, 0));
    item->setInterpolationAngularVelocity(btVector3(0, 0, 0));
  }
  return out;
}

}  // namespace stowsim::validator::internal
