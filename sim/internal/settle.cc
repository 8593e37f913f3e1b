#include "sim/internal/settle.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include <btBulletDynamicsCommon.h>

#include "sim/bullet_bodies.h"

namespace stowsim::sim::internal {
namespace {

constexpr double kMaxProtrusion = 0.02;  // how far an item may lean out of the opening (m)

/// Owns every Bullet object of one settling run.
class World {
 public:
  World()
      : collision_config_(PodCollisionInfo()),
        dispatcher_(&collision_config_),
        world_(&dispatcher_, &broadphase_, &solver_, &collision_config_) {
    world_.setGravity(btVector3(0, 0, -9.81));
    world_.getSolverInfo().m_numIterations = 12;
  }
  ~World() {
    for (int i = world_.getNumCollisionObjects() - 1; i >= 0; --i) {
      btCollisionObject* obj = world_.getCollisionObjectArray()[i];
      if (auto* body = btRigidBody::upcast(obj)) {
        world_.removeRigidBody(body);
        delete body;
      }
    }
  }

  btRigidBody* AddStaticBox(const StaticBox& box) { return Add(MakeStaticBox(box)); }

  btRigidBody* AddItem(const SceneItem& item) {
    btRigidBody* body = Add(MakeItemBody(item));
    items_.push_back(body);
    return body;
  }

  /// A fabric wall in its current shape: a static triangle mesh. Returns its body.
  btRigidBody* AddWall(const TriangleMesh& shape) { return Add(MakeWallBody(shape)); }

  /// Replaces a wall body by one in a new shape.
  btRigidBody* ReplaceWall(btRigidBody* old, const TriangleMesh& shape) {
    world_.removeRigidBody(old);
    delete old;
    return AddWall(shape);
  }

  /// Normal contact forces (N) that items press onto `wall` with, at their points in B.
  std::vector<std::pair<Eigen::Vector3d, double>> WallForces(const btRigidBody* wall, double dt) {
    std::vector<std::pair<Eigen::Vector3d, double>> forces;
    for (int i = 0; i < dispatcher_.getNumManifolds(); ++i) {
      const btPersistentManifold* manifold = dispatcher_.getManifoldByIndexInternal(i);
      const bool wall_is_0 = manifold->getBody0() == wall;
      if (!wall_is_0 && manifold->getBody1() != wall) continue;
      for (int c = 0; c < manifold->getNumContacts(); ++c) {
        const btManifoldPoint& pt = manifold->getContactPoint(c);
        const btVector3& p = wall_is_0 ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB();
        forces.emplace_back(ToEigen(p), pt.getAppliedImpulse() / dt);
      }
    }
    return forces;
  }

  void Step(double dt) { world_.stepSimulation(dt, 1, dt); }

  /// Deepest rigid-rigid penetration (m, >= 0) of the true surfaces (margins removed).
  double RigidPenetration() {
    world_.performDiscreteCollisionDetection();
    double worst = 0;
    for (int i = 0; i < dispatcher_.getNumManifolds(); ++i) {
      const btPersistentManifold* manifold = dispatcher_.getManifoldByIndexInternal(i);
      // Hull margins sit outside the hull; box margins inside the box.
      double margins = 0;
      for (const btCollisionObject* obj : {manifold->getBody0(), manifold->getBody1()}) {
        if (obj->getCollisionShape()->getShapeType() == CONVEX_HULL_SHAPE_PROXYTYPE)
          margins += kItemMargin;
      }
      for (int c = 0; c < manifold->getNumContacts(); ++c) {
        worst = std::max(worst, -(manifold->getContactPoint(c).getDistance() + margins));
      }
    }
    return worst;
  }

  const std::vector<btRigidBody*>& items() const { return items_; }

  /// Whether some item's bounding box (Bullet's, which holds the whole shape
  /// and its margin) lies wholly below z = 0, the shelf floor's top.
  bool AnyItemBelowFloor() const {
    for (const btRigidBody* body : items_) {
      btVector3 lo, hi;
      body->getAabb(lo, hi);
      if (hi.z() < 0) return true;
    }
    return false;
  }

 private:
  /// Adds the body to the world; the world owns the body (deleted in ~World),
  /// shapes_ and meshes_ the rest.
  btRigidBody* Add(BulletBody built) {
    btRigidBody* body = built.body.release();
    world_.addRigidBody(body);
    if (built.mesh) meshes_.push_back(std::move(built.mesh));
    shapes_.push_back(std::move(built.shape));
    return body;
  }

  btDefaultCollisionConfiguration collision_config_;
  btCollisionDispatcher dispatcher_;
  btDbvtBroadphase broadphase_;
  btSequentialImpulseConstraintSolver solver_;
  btDiscreteDynamicsWorld world_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<btRigidBody*> items_;
  std::vector<std::unique_ptr<btTriangleMesh>> meshes_;
};

/// Barycentric coordinates of p in triangle (a, b, c), all 2-D.
bool Barycentric2(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                  const Eigen::Vector2d& c, Eigen::Vector3d* w) {
  const Eigen::Vector2d v0 = b - a, v1 = c - a, v2 = p - a;
  const double den = v0.x() * v1.y() - v1.x() * v0.y();
  if (std::abs(den) < 1e-14) return false;
  const double s = (v2.x() * v1.y() - v1.x() * v2.y()) / den;
  const double t = (v0.x() * v2.y() - v2.x() * v0.y()) / den;
  *w = Eigen::Vector3d(1 - s - t, s, t);
  return w->minCoeff() >= -1e-9;
}

/// The rest shape displaced outward by the response to contact forces: each
/// force F at wall coordinates (u_c, v_c) pushes the fabric out by
/// F / stiffness * exp(-r^2 / (2 spread^2)), windowed to zero at the sewn edges,
/// the total capped at config.wall_max_deflection.
TriangleMesh DeflectWall(const TriangleMesh& rest, WallFace face, const PodGeometry& pod,
                         const SceneConfig& config,
                         const std::vector<std::pair<Eigen::Vector3d, double>>& forces) {
  const int n = config.wall_nodes;
  const Eigen::Vector3d normal = PodGeometry::OutwardNormal(face);
  TriangleMesh out = rest;
  if (forces.empty()) return out;
  const TriangleMesh nominal = pod.NominalWall(face, n);
  const double s2 = 2 * config.wall_spread * config.wall_spread;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const int k = j * n + i;
      const double window = std::sin(M_PI * i / (n - 1)) * std::sin(M_PI * j / (n - 1));
      if (window <= 0) continue;
      double d = 0;
      for (const auto& [p, f] : forces) {
        const Eigen::Vector3d r = p - nominal.vertices[k];
        const double r2 = (r - r.dot(normal) * normal).squaredNorm();
        d += f / config.wall_stiffness * std::exp(-r2 / s2);
      }
      out.vertices[k] += normal * std::min(d * window, config.wall_max_deflection);
    }
  }
  return out;
}

}  // namespace

bool IsFabric(WallFace face) { return face != WallFace::kBottom; }

std::array<TriangleMesh, kNumWallFaces> RestWalls(
    const PodGeometry& pod, int nodes, const std::array<BulgeField, kNumWallFaces>& bulges) {
  std::array<TriangleMesh, kNumWallFaces> walls;
  for (int f = 0; f < kNumWallFaces; ++f) {
    const auto face = static_cast<WallFace>(f);
    walls[f] = pod.NominalWall(face, nodes);
    if (!IsFabric(face)) continue;
    const Eigen::Vector3d n = PodGeometry::OutwardNormal(face);
    for (int j = 0; j < nodes; ++j) {
      for (int i = 0; i < nodes; ++i) {
        const double u = static_cast<double>(i) / (nodes - 1),
                     v = static_cast<double>(j) / (nodes - 1);
        walls[f].vertices[j * nodes + i] += n * bulges[f].Displacement(u, v);
      }
    }
  }
  return walls;
}

double WallPenetration(const std::vector<TriangleMesh>& items_B,
                       const std::array<TriangleMesh, kNumWallFaces>& walls) {
  double worst = 0;
  for (int f = 0; f < kNumWallFaces; ++f) {
    const Eigen::Vector3d n = PodGeometry::OutwardNormal(static_cast<WallFace>(f));
    // In-plane axes: the two coordinates other than the normal's.
    int a0 = 0, a1 = 1;
    if (std::abs(n.x()) > 0.5) {
      a0 = 1;
      a1 = 2;
    } else if (std::abs(n.y()) > 0.5) {
      a0 = 0;
      a1 = 2;
    }
    const TriangleMesh& wall = walls[f];
    for (const TriangleMesh& item : items_B) {
      for (const Eigen::Vector3d& p : item.vertices) {
        const Eigen::Vector2d q(p[a0], p[a1]);
        for (const auto& t : wall.triangles) {
          const Eigen::Vector3d& A = wall.vertices[t[0]];
          const Eigen::Vector3d& B = wall.vertices[t[1]];
          const Eigen::Vector3d& C = wall.vertices[t[2]];
          Eigen::Vector3d w;
          if (!Barycentric2(q, {A[a0], A[a1]}, {B[a0], B[a1]}, {C[a0], C[a1]}, &w)) continue;
          const Eigen::Vector3d s = w[0] * A + w[1] * B + w[2] * C;
          worst = std::max(worst, (p - s).dot(n));
          break;
        }
      }
    }
  }
  return worst;
}

SettleResult Settle(const SceneConfig& config, const PodGeometry& pod,
                    std::vector<SceneItem>* items, std::array<TriangleMesh, kNumWallFaces>* walls) {
  World world;
  const double stop = kBackstop;
  // Rigid parts: the shelf floor, the lip, and stops behind the fabric (the pod frame).
  for (const StaticBox& box : PodFrameBoxes(pod)) world.AddStaticBox(box);

  // The fabric walls: static meshes in their current shape, reshaped between
  // rounds by the contact forces the items press onto them (see the header).
  std::array<btRigidBody*, kNumWallFaces> wall_body{};
  const std::array<TriangleMesh, kNumWallFaces> rest = *walls;
  for (int f = 0; f < kNumWallFaces; ++f) {
    if (IsFabric(static_cast<WallFace>(f))) wall_body[f] = world.AddWall((*walls)[f]);
  }
  for (const SceneItem& item : *items) world.AddItem(item);

  SettleResult result;
  const int rounds = config.wall_response_rounds + 1;
  for (int round = 0; round < rounds; ++round) {
    if (round > 0) {
      for (int f = 0; f < kNumWallFaces; ++f) {
        if (wall_body[f] == nullptr) continue;
        (*walls)[f] = DeflectWall(rest[f], static_cast<WallFace>(f), pod, config,
                                  world.WallForces(wall_body[f], config.timestep));
        wall_body[f] = world.ReplaceWall(wall_body[f], (*walls)[f]);
      }
    }
    // At rest when, over a window of rest_steps, every item's mean linear and
    // angular speed stayed under the thresholds: robust to contact jitter,
    // which keeps instantaneous velocities flickering around any threshold.
    result.at_rest = false;
    std::vector<btTransform> window_start;
    const auto snapshot = [&] {
      window_start.clear();
      for (const btRigidBody* body : world.items())
        window_start.push_back(body->getWorldTransform());
    };
    snapshot();
    const double window_s = config.rest_steps * config.timestep;
    const int budget = config.max_steps - result.steps;
    for (int k = 1; k <= budget; ++k) {
      world.Step(config.timestep);
      ++result.steps;
      if (k % config.rest_steps != 0) continue;
      // An item wholly below the floor's top has fallen out of the opening:
      // nothing can bring it back, so the attempt ends as the acceptance check
      // below would end it, without settling the rest for max_steps.
      if (world.AnyItemBelowFloor()) {
        result.rejection = "item left the pod";
        return result;
      }
      bool still = true;
      for (size_t i = 0; i < world.items().size() && still; ++i) {
        const btTransform& now = world.items()[i]->getWorldTransform();
        const double moved = (now.getOrigin() - window_start[i].getOrigin()).length();
        const double turned = now.getRotation().angleShortestPath(window_start[i].getRotation());
        still = moved <= config.rest_linear * window_s && turned <= config.rest_angular * window_s;
      }
      if (still) {
        result.at_rest = true;
        break;
      }
      snapshot();
    }
  }

  for (size_t i = 0; i < items->size(); ++i) {
    (*items)[i].X_BI = ToEigenPose(world.items()[i]->getWorldTransform());
  }

  // Acceptance: inside the pod, no deep penetration, at rest.
  std::vector<TriangleMesh> items_B;
  for (const SceneItem& item : *items) items_B.push_back(item.MeshInB());
  // An item that left the pod names the rejection before one that sticks out,
  // as the early stop above does.
  std::vector<Eigen::AlignedBox3d> boxes;
  for (const TriangleMesh& m : items_B) boxes.push_back(m.Bounds());
  const auto left = [&](const Eigen::AlignedBox3d& b) {
    return b.center().x() < 0 || b.center().z() < 0 || b.max().z() > pod.height + stop;
  };
  const auto sticks_out = [](const Eigen::AlignedBox3d& b) {
    return b.min().x() < -kMaxProtrusion;
  };
  if (std::any_of(boxes.begin(), boxes.end(), left)) {
    result.rejection = "item left the pod";
  } else if (std::any_of(boxes.begin(), boxes.end(), sticks_out)) {
    result.rejection = "item sticks out of the opening";
  }
  const double rigid_pen = world.RigidPenetration();
  const double wall_pen = WallPenetration(items_B, *walls);
  result.max_penetration = std::max(rigid_pen, wall_pen);
  if (result.rejection.empty() && result.max_penetration > config.max_penetration) {
    result.rejection = "penetration above limit";
  }
  if (result.rejection.empty() && !result.at_rest) result.rejection = "never came to rest";
  return result;
}

}  // namespace stowsim::sim::internal
