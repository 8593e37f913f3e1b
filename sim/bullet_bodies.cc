#include "sim/bullet_bodies.h"

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btBvhTriangleMeshShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>

namespace stowsim::sim {

btVector3 ToBullet(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d ToEigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

btDefaultCollisionConstructionInfo PodCollisionInfo() {
  btDefaultCollisionConstructionInfo info;
  info.m_defaultMaxPersistentManifoldPoolSize = kPodCollisionPool;
  info.m_defaultMaxCollisionAlgorithmPoolSize = kPodCollisionPool;
  return info;
}

btTransform ToBulletPose(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.rotation());
  return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), ToBullet(X.translation()));
}

Eigen::Isometry3d ToEigenPose(const btTransform& T) {
  const btQuaternion q = T.getRotation();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized().toRotationMatrix();
  X.translation() = ToEigen(T.getOrigin());
  return X;
}

std::array<StaticBox, 6> PodFrameBoxes(const PodGeometry& pod) {
  const double w2 = pod.width / 2, t = pod.wall_thickness, stop = kBackstop;
  return {{
      {{-0.05, -w2 - stop, -t}, {pod.depth + stop, w2 + stop, 0}, 0.5},
      {{-pod.lip_thickness, -w2, 0}, {0, w2, pod.lip_height}, 0.6},
      {{0, w2 + stop, 0}, {pod.depth + stop, w2 + stop + t, pod.height + stop}, 0.5},
      {{0, -w2 - stop - t, 0}, {pod.depth + stop, -w2 - stop, pod.height + stop}, 0.5},
      {{pod.depth + stop, -w2 - stop, 0},
       {pod.depth + stop + t, w2 + stop, pod.height + stop},
       0.5},
      {{0, -w2 - stop, pod.height + stop},
       {pod.depth + stop, w2 + stop, pod.height + stop + t},
       0.5},
  }};
}

BulletBody MakeStaticBox(const StaticBox& box) {
  BulletBody out;
  out.shape = std::make_unique<btBoxShape>(ToBullet((box.hi - box.lo) / 2));
  btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, out.shape.get());
  out.body = std::make_unique<btRigidBody>(info);
  out.body->setWorldTransform(
      btTransform(btQuaternion::getIdentity(), ToBullet((box.hi + box.lo) / 2)));
  out.body->setFriction(box.friction);
  out.body->setRestitution(0);
  return out;
}

BulletBody MakeWallBody(const TriangleMesh& wall_B) {
  BulletBody out;
  out.mesh = std::make_unique<btTriangleMesh>(true, false);
  for (const auto& t : wall_B.triangles) {
    out.mesh->addTriangle(ToBullet(wall_B.vertices[t[0]]), ToBullet(wall_B.vertices[t[1]]),
                          ToBullet(wall_B.vertices[t[2]]));
  }
  auto tri_shape = std::make_unique<btBvhTriangleMeshShape>(out.mesh.get(), true);
  tri_shape->setMargin(kWallMargin);
  btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, tri_shape.get());
  out.shape = std::move(tri_shape);
  out.body = std::make_unique<btRigidBody>(info);
  out.body->setFriction(kWallFriction);
  out.body->setRestitution(0);
  return out;
}

BulletBody MakeItemBody(const SceneItem& item) {
  BulletBody out;
  auto hull = std::make_unique<btConvexHullShape>();
  for (const auto& v : item.mesh_I.vertices) hull->addPoint(ToBullet(v), false);
  hull->recalcLocalAabb();
  hull->setMargin(kItemMargin);
  btVector3 inertia(0, 0, 0);
  hull->calculateLocalInertia(item.mass, inertia);
  btRigidBody::btRigidBodyConstructionInfo info(item.mass, nullptr, hull.get(), inertia);
  info.m_friction = item.friction;
  info.m_rollingFriction = 0.01;
  info.m_spinningFriction = 0.01;
  info.m_restitution = 0;
  info.m_linearDamping = 0.5;
  info.m_angularDamping = 0.9;
  out.shape = std::move(hull);
  out.body = std::make_unique<btRigidBody>(info);
  out.body->setWorldTransform(ToBulletPose(item.X_BI));
  out.body->setActivationState(DISABLE_DEACTIVATION);
  out.body->setCcdMotionThreshold(0.005);
  out.body->setCcdSweptSphereRadius(0.003);
  return out;
}

}  // namespace stowsim::sim
