#pragma once
/// @file Test support: a reference ray caster (Bullet) for rendered depth and masks.
///
/// One ray through each pixel centre (u, v) given by CameraIntrinsics::Ray; an
/// independent implementation of ray/triangle intersection to check the
/// rasteriser against.

#include <memory>
#include <vector>

#include <btBulletCollisionCommon.h>
#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/geometry.h"
#include "sim/renderer.h"

namespace stowsim::sim::testing {

class BulletRayCaster {
 public:
  explicit BulletRayCaster(const std::vector<RenderMesh>& elements)
      : dispatcher_(&configuration_),
        world_(std::make_unique<btCollisionWorld>(&dispatcher_, &broadphase_, &configuration_)) {
    for (const RenderMesh& element : elements) {
      auto mesh = std::make_unique<btTriangleMesh>();
      for (const Eigen::Vector3i& tri : element.mesh->triangles) {
        const auto& v = element.mesh->vertices;
        mesh->addTriangle(ToBullet(v[tri[0]]), ToBullet(v[tri[1]]), ToBullet(v[tri[2]]));
      }
      auto shape = std::make_unique<btBvhTriangleMeshShape>(mesh.get(), true);
      auto object = std::make_unique<btCollisionObject>();
      object->setCollisionShape(shape.get());
      object->setUserIndex(element.id);
      world_->addCollisionObject(object.get());
      meshes_.push_back(std::move(mesh));
      shapes_.push_back(std::move(shape));
      objects_.push_back(std::move(object));
    }
    world_->updateAabbs();
  }

  ~BulletRayCaster() {
    for (auto& object : objects_) world_->removeCollisionObject(object.get());
    world_.reset();
  }

  /// Casts from `from_B` to `to_B`; returns false on a miss, else the hit
  /// fraction along the segment and the id of the element hit.
  bool Cast(const Eigen::Vector3d& from_B, const Eigen::Vector3d& to_B, double* fraction,
            int* id) const {
    btCollisionWorld::ClosestRayResultCallback callback(ToBullet(from_B), ToBullet(to_B));
    world_->rayTest(ToBullet(from_B), ToBullet(to_B), callback);
    if (!callback.hasHit()) return false;
    *fraction = callback.m_closestHitFraction;
    *id = callback.m_collisionObject->getUserIndex();
    return true;
  }

 private:
  static btVector3 ToBullet(const Eigen::Vector3d& p) { return btVector3(p.x(), p.y(), p.z()); }

  btDefaultCollisionConfiguration configuration_;
  btCollisionDispatcher dispatcher_;
  btDbvtBroadphase broadphase_;
  std::vector<std::unique_ptr<btTriangleMesh>> meshes_;
  std::vector<std::unique_ptr<btBvhTriangleMeshShape>> shapes_;
  std::vector<std::unique_ptr<btCollisionObject>> objects_;
  std::unique_ptr<btCollisionWorld> world_;
};

// Depth (z along the optical axis, 0 on a miss) and hit id per pixel centre.
struct Reference {
  cv::Mat depth;  // CV_32FC1
  cv::Mat mask;   // CV_8UC1
};

inline Reference RayCast(const std::vector<RenderMesh>& elements, const CameraIntrinsics& k,
                         const Eigen::Isometry3d& X_BC, double far_m) {
  const BulletRayCaster caster(elements);
  Reference ref;
  ref.depth = cv::Mat::zeros(k.height, k.width, CV_32FC1);
  ref.mask = cv::Mat::zeros(k.height, k.width, CV_8UC1);
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      // Ray() has unit z, so the hit fraction times far_m is the z-depth.
      const Eigen::Vector3d to_B = X_BC * (far_m * k.Ray(u, v));
      double fraction = 0.0;
      int id = 0;
      if (caster.Cast(X_BC.translation(), to_B, &fraction, &id)) {
        ref.depth.at<float>(v, u) = static_cast<float>(fraction * far_m);
        ref.mask.at<uint8_t>(v, u) = static_cast<uint8_t>(id);
      }
    }
  }
  return ref;
}

}  // namespace stowsim::sim::testing
