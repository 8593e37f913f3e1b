#include "sim/scene_generator.h"

#include <algorithm>
#include <cmath>

#include "core/rng.h"
#include "sim/internal/settle.h"
#include "sim/internal/spawner.h"
#include "sim/internal/wall_bulge.h"

namespace stowsim::sim {
namespace {

// Independent random streams of one attempt, so adding draws to one part
// (say, the light) does not change another (the items).
enum Stream : uint64_t { kPod = 1, kWalls, kItems, kCamera, kLight };
// The streams of the scene itself, whatever its attempts: derived from the seed
// by a key no attempt index reaches (settle.max_attempts <= 1000).
constexpr uint64_t kSceneStreams = uint64_t{1} << 40;
enum SceneStream : uint64_t { kGaps = 1 };

double Draw(Rng& rng, const Range& r) { return rng.Uniform(r.first, r.second); }

Eigen::Vector3d RandomUnit(Rng& rng) {
  Eigen::Vector3d v(rng.Normal(), rng.Normal(), rng.Normal());
  return v.normalized();
}

Eigen::Isometry3d CameraPose(const SceneConfig& config, Rng& rng) {
  Eigen::Vector3d eye(config.eye[0], config.eye[1], config.eye[2]);
  const Eigen::Vector3d target(config.target[0], config.target[1], config.target[2]);
  const double jp = config.jitter_position;
  eye += Eigen::Vector3d(rng.Uniform(-jp, jp), rng.Uniform(-jp, jp), rng.Uniform(-jp, jp));
  Eigen::Isometry3d X_BC = LookAt(eye, target, Eigen::Vector3d::UnitZ());
  if (config.jitter_rotation_deg > 0) {
    const double angle = rng.Uniform(0, config.jitter_rotation_deg) * M_PI / 180.0;
    X_BC.linear() = X_BC.linear() * Eigen::AngleAxisd(angle, RandomUnit(rng)).toRotationMatrix();
  }
  return X_BC;
}

}  // namespace

Scene GenerateScene(const SceneConfig& config, uint64_t seed) {
  const PodDescription& description = config.pod;
  Scene scene;
  scene.family = config.name;
  scene.seed = seed;
  Rng gap_rng(Rng::DeriveSeed(Rng::DeriveSeed(seed, kSceneStreams), kGaps));
  const int gaps = internal::GapCount(config, gap_rng);
  for (int attempt = 0; attempt < config.max_attempts; ++attempt) {
    const uint64_t attempt_seed = Rng::DeriveSeed(seed, static_cast<uint64_t>(attempt));
    Rng pod_rng(Rng::DeriveSeed(attempt_seed, kPod));
    PodGeometry pod;
    pod.width = Draw(pod_rng, config.width);
    pod.height = Draw(pod_rng, config.height);
    pod.depth = Draw(pod_rng, config.depth);
    pod.wall_thickness = description.wall_thickness;
    pod.lip_height = description.lip_height;
    pod.lip_thickness = description.lip_thickness;

    Rng wall_rng(Rng::DeriveSeed(attempt_seed, kWalls));
    std::array<internal::BulgeField, kNumWallFaces> bulges;
    for (int f = 0; f < kNumWallFaces; ++f) {
      if (internal::IsFabric(static_cast<WallFace>(f))) {
        bulges[f] =
            internal::BulgeField::Sample(wall_rng, config.wall_bulge.first,
                                         config.wall_bulge.second, config.wall_inward_fraction);
      }
    }
    Rng item_rng(Rng::DeriveSeed(attempt_seed, kItems));
    std::vector<SceneItem> items = internal::SpawnItems(config, pod, bulges, gaps, item_rng);

    scene.attempts = attempt + 1;
    double volume = 0;
    for (const SceneItem& item : items) volume += item.volume;
    const double gcu = volume / pod.InteriorVolume();
    if (items.empty() || gcu < config.gcu.first || gcu > config.gcu.second) {
      ++scene.rejections.by_reason["gcu outside range"];
      continue;
    }
    // The walls draw nothing: built only for an attempt that gets this far.
    std::array<TriangleMesh, kNumWallFaces> walls =
        internal::RestWalls(pod, config.wall_nodes, bulges);
    const internal::SettleResult settled = internal::Settle(config, pod, &items, &walls);
    if (!settled.rejection.empty()) {
      ++scene.rejections.by_reason[settled.rejection];
      continue;
    }

    scene.pod = pod;
    scene.walls = std::move(walls);
    scene.lip = pod.LipMesh();
    scene.items = std::move(items);
    scene.gcu = gcu;
    scene.settle_steps = settled.steps;
    scene.max_penetration = settled.max_penetration;
    for (int f = 0; f < kNumWallFaces; ++f) {
      const Eigen::Vector3d n = PodGeometry::OutwardNormal(static_cast<WallFace>(f));
      const TriangleMesh nominal = pod.NominalWall(static_cast<WallFace>(f), config.wall_nodes);
      double deviation = 0;
      for (size_t k = 0; k < nominal.vertices.size(); ++k) {
        deviation = std::max(deviation,
                             std::abs((scene.walls[f].vertices[k] - nominal.vertices[k]).dot(n)));
      }
      scene.wall_deviation[f] = deviation;
    }

    Rng camera_rng(Rng::DeriveSeed(attempt_seed, kCamera));
    scene.intrinsics = config.intrinsics;
    scene.X_BC = CameraPose(config, camera_rng);

    Rng light_rng(Rng::DeriveSeed(attempt_seed, kLight));
    // Light from above and behind the camera, jittered.
    Eigen::Vector3d dir(1.0, -0.25, -0.8);
    const double jitter = config.light_jitter_deg * M_PI / 180.0;
    dir = Eigen::AngleAxisd(light_rng.Uniform(-jitter, jitter), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(light_rng.Uniform(-jitter, jitter), Eigen::Vector3d::UnitY()) * dir;
    scene.light.direction_B = dir.normalized();
    scene.light.intensity = Draw(light_rng, config.light_intensity);
    scene.light.ambient = Draw(light_rng, config.light_ambient);
    return scene;
  }
  throw SceneGenerationError(config.file + ": seed " + std::to_string(seed) + ": all " +
                             std::to_string(config.max_attempts) +
                             " attempts rejected; raise settle.max_attempts or relax the family");
}

}  // namespace stowsim::sim
