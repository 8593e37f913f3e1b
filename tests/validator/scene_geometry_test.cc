// The cost geometry of a generated scene holds its true meshes, and the cost
// field built from it matches brute-force SDFs of those meshes: settled (bulged,
// deflected) walls and settled items of every shape the default family spawns.
#include "validator/scene_geometry.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "core/rng.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"
#include "tests/validator/testing/meshes.h"
#include "tests/validator/testing/reference_sdf.h"

namespace stowsim::validator {
namespace {

sim::Scene DefaultScene(uint64_t seed) {
  const sim::SceneConfig config =
      sim::LoadSceneConfig(std::string(STOWSIM_SOURCE_ROOT) + "/scenes/default.yaml");
  return sim::GenerateScene(config, seed);
}

TEST(SceneGeometryTest, CopiesTheTrueMeshesInTheBinFrame) {
  const sim::Scene scene = DefaultScene(3);
  const CostGeometry g = CostGeometryFromScene(scene);
  for (int f = 0; f < kNumWallFaces; ++f) {
    EXPECT_EQ(g.walls[f].vertices, scene.walls[f].vertices);
    EXPECT_EQ(g.walls[f].triangles, scene.walls[f].triangles);
  }
  EXPECT_EQ(g.lip.vertices, scene.lip.vertices);
  ASSERT_EQ(g.items.size(), scene.items.size());
  for (size_t i = 0; i < g.items.size(); ++i) {
    EXPECT_EQ(g.items[i].vertices, scene.items[i].MeshInB().vertices);
  }
  EXPECT_EQ(g.width, scene.pod.width);
  EXPECT_EQ(g.height, scene.pod.height);
  EXPECT_EQ(g.depth, scene.pod.depth);
}

TEST(SceneGeometryTest, FieldMatchesBruteForceSdfsOfTheSettledScene) {
  const uint64_t seed = testing::TestSeed() % 1000;
  const sim::Scene scene = DefaultScene(seed);
  const CostGeometry g = CostGeometryFromScene(scene);
  const CostField field(g);
  ASSERT_EQ(field.num_elements(), CostField::kNumWalls + static_cast<int>(g.items.size()));
  Rng rng(testing::TestSeed());
  const int n_nodes = static_cast<int>(std::lround(std::sqrt(g.walls[0].vertices.size())));
  double worst = 0;
  int near = 0;
  for (int n = 0; n < testing::TestCount(1500); ++n) {
    const Eigen::Vector3d p(rng.Uniform(-0.03, g.depth + 0.03),
                            rng.Uniform(-g.width / 2 - 0.03, g.width / 2 + 0.03),
                            rng.Uniform(-0.03, g.height + 0.03));
    for (int e = 0; e < field.num_elements(); ++e) {
      double exact;
      if (e < CostField::kNumWalls) {
        if (e == 3) continue;  // the bottom is flat; its lip is checked in cost_field_test
        exact =
            testing::ReferenceWallSdf(g.walls[e], scene.pod, static_cast<WallFace>(e), n_nodes, p);
      } else {
        exact = testing::ReferenceClosedSdf(g.items[e - CostField::kNumWalls], p);
      }
      if (std::abs(exact) >= CostField::kExactBand) continue;
      ++near;
      const double value = field.Sdf(e, p);
      worst = std::max(worst, std::abs(value - exact));
      if (std::abs(exact) > 1e-3) {
        EXPECT_EQ(value < 0, exact < 0) << field.ElementName(e) << " at " << p.transpose();
      }
    }
  }
  EXPECT_LE(worst, 1e-3) << "seed " << seed;
  EXPECT_GT(near, 1000);
}

}  // namespace
}  // namespace stowsim::validator
