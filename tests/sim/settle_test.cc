// The compliant fabric walls (sim/internal/settle.h): a wall deflects outward
// where an item presses on it, more for softer fabric, and not where nothing
// touches it; the deflection vanishes on the sewn edges. An item that falls
// out of the opening ends the attempt without a full settle.
#include "sim/internal/settle.h"

#include <gtest/gtest.h>

#include "sim/internal/item_library.h"
#include "sim/scene_config.h"

namespace stowsim::sim::internal {
namespace {

/// Largest outward displacement of `wall` from its nominal plane (m).
double OutwardDeflection(const TriangleMesh& wall, const PodGeometry& pod, WallFace face, int n) {
  const TriangleMesh nominal = pod.NominalWall(face, n);
  const Eigen::Vector3d normal = PodGeometry::OutwardNormal(face);
  double worst = 0;
  for (size_t k = 0; k < nominal.vertices.size(); ++k) {
    worst = std::max(worst, (wall.vertices[k] - nominal.vertices[k]).dot(normal));
  }
  return worst;
}

/// A heavy tall box tipped against the left wall, leaning on it.
struct LeaningBox {
  SceneConfig config;
  PodGeometry pod;
  std::vector<SceneItem> items;

  explicit LeaningBox(double stiffness) {
    config = LoadSceneConfig(std::string(STOWSIM_SOURCE_ROOT) + "/scenes/default.yaml");
    config.wall_stiffness = stiffness;
    config.wall_bulge = {0, 0};
    SceneItem box;
    box.family = "box";
    box.mesh_path = std::string(STOWSIM_SOURCE_ROOT) + "/assets/items/box.obj";
    box.scale = Eigen::Vector3d(0.10, 0.04, 0.20);
    box.mesh_I = GetUnitMesh(box.mesh_path).mesh.Scaled(box.scale);
    box.mass = 1.5;
    box.friction = 0.6;
    // Standing near the left wall, tilted 20 degrees toward it: it falls against the fabric.
    box.X_BI = Eigen::Isometry3d::Identity();
    box.X_BI.linear() = Eigen::AngleAxisd(-0.35, Eigen::Vector3d::UnitX()).toRotationMatrix();
    box.X_BI.translation() = Eigen::Vector3d(0.14, pod.width / 2 - 0.07, 0.105);
    items.push_back(box);
  }

  std::array<TriangleMesh, kNumWallFaces> Settled() {
    std::array<BulgeField, kNumWallFaces> flat;
    auto walls = RestWalls(pod, config.wall_nodes, flat);
    const SettleResult result = Settle(config, pod, &items, &walls);
    EXPECT_TRUE(result.at_rest);
    return walls;
  }
};

TEST(SettleTest, WallDeflectsWhereAnItemLeansOnIt) {
  LeaningBox scene(250.0);
  const auto walls = scene.Settled();
  const int n = scene.config.wall_nodes;
  const double left = OutwardDeflection(walls[0], scene.pod, WallFace::kLeft, n);
  const double right = OutwardDeflection(walls[1], scene.pod, WallFace::kRight, n);
  EXPECT_GT(left, 0.002) << "the leaning box should push the left wall out";
  EXPECT_LT(right, 1e-9) << "nothing touches the right wall";
  // Sewn edges stay on the frame.
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(walls[0].vertices[i].y(), scene.pod.width / 2, 1e-12);
  }
}

TEST(SettleTest, SofterFabricDeflectsMore) {
  LeaningBox stiff(1000.0), soft(100.0);
  const int n = stiff.config.wall_nodes;
  const double d_stiff = OutwardDeflection(stiff.Settled()[0], stiff.pod, WallFace::kLeft, n);
  const double d_soft = OutwardDeflection(soft.Settled()[0], soft.pod, WallFace::kLeft, n);
  EXPECT_GT(d_soft, 2.0 * d_stiff) << "soft " << d_soft << " m, stiff " << d_stiff << " m";
}

TEST(SettleTest, WallPenetrationMeasuresDepthBeyondTheSurface) {
  PodGeometry pod;
  std::array<BulgeField, kNumWallFaces> flat;
  const auto walls = RestWalls(pod, 9, flat);
  TriangleMesh probe;
  probe.vertices = {Eigen::Vector3d(0.1, pod.width / 2 + 0.003, 0.1),  // 3 mm through the left wall
                    Eigen::Vector3d(0.1, 0.0, 0.1)};
  EXPECT_NEAR(WallPenetration({probe}, walls), 0.003, 1e-12);
}

TEST(SettleTest, AnItemFallingOutOfTheOpeningEndsTheAttemptEarly) {
  LeaningBox scene(250.0);
  // A second box in the air in front of the opening, beyond the shelf floor's
  // front edge: it falls past the floor and can never come back.
  SceneItem outside = scene.items[0];
  outside.X_BI = Eigen::Isometry3d::Identity();
  outside.X_BI.translation() = Eigen::Vector3d(-0.20, 0.0, 0.12);
  scene.items.push_back(outside);
  std::array<BulgeField, kNumWallFaces> flat;
  auto walls = RestWalls(scene.pod, scene.config.wall_nodes, flat);
  const SettleResult result = Settle(scene.config, scene.pod, &scene.items, &walls);
  EXPECT_EQ(result.rejection, "item left the pod");
  // Falling 12 cm plus the item's height takes about 0.2 s: the attempt stops
  // within a few rest windows instead of running all max_steps.
  EXPECT_LT(result.steps, scene.config.max_steps / 4) << result.steps << " steps";
}

}  // namespace
}  // namespace stowsim::sim::internal
