// `stowsim generate`, `inspect`, `export-episode` and `cost`: datasets of
// labelled episodes and the static cost metric on them.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "apps/commands.h"
#include "core/atomic_file.h"
#include "core/enum_names.h"
#include "core/errors.h"
#include "core/share_dir.h"
#include "eval/evaluation.h"
#include "generator/generate.h"
#include "generator/perceive.h"
#include "io/dataset.h"
#include "io/image_file.h"
#include "io/mesh/mesh_io.h"
#include "io/rgbd_view.h"
#include "io/scene_io.h"
#include "sim/scene_config.h"
#include "validator/scene_geometry.h"
#include "validator/static_cost.h"

namespace stowsim::apps {
namespace {

using io::Episode;

/// Parses "i/N" (0 <= i < N).
void ParseShard(const std::string& text, int* index, int* count) {
  int i = -1, n = -1;
  char slash = 0, extra = 0;
  std::istringstream in(text);
  if (!(in >> i >> slash >> n) || slash != '/' || (in >> extra) || n < 1 || i < 0 || i >= n) {
    ThrowInputError("command line", "--shard", text, "must be i/N with 0 <= i < N, e.g. 3/16");
  }
  *index = i;
  *count = n;
}

/// Finds episode `index` in the dataset at `dir`.
Episode FindEpisode(const std::string& dir, uint64_t index) {
  const io::DatasetIndex dataset = io::OpenDatasets({dir});
  for (const io::DatasetIndex::Entry& e : dataset.entries) {
    if (e.episode != index) continue;
    for (Episode& ep : io::ReadShard(dataset.shards[e.shard].path)) {
      if (ep.index == index) return std::move(ep);
    }
  }
  ThrowInputError(dir, "--episode", std::to_string(index),
                  "no such episode in the dataset's complete shards");
}

std::string PlacementText(const BladePlacement& p) {
  const auto a = PoseToArray(p.X_BP);
  char buf[200];
  std::snprintf(buf, sizeof buf, "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.4f", a[0], a[1], a[2], a[3],
                a[4], a[5], a[6], p.extension);
  return buf;
}

}  // namespace

Command AddGenerateCommand(CLI::App& root) {
  auto opt = std::make_shared<generator::GenerateOptions>();
  auto shard = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  opt->config_path = StowsimRoot() + "/scenes/default.yaml";
  CLI::App* cmd = root.add_subcommand(
      "generate",
      "Generate labelled episodes into HDF5 shards (docs/dataset.md).\n"
      "Each episode: a settled scene, its noisy RGB-D view and mask, the production policy's\n"
      "strategy and trajectory, the true affordance set and (unless --no-perception) the\n"
      "reconstruction and voxel channels made from the view alone. Complete shards are skipped on "
      "a\n"
      "rerun, so a killed run resumes where it stopped; a shard of another run (another seed,\n"
      "size, family or data version) is refused. The same options give byte-identical\n"
      "shards, whatever --threads is.");
  cmd->add_option("--config", opt->config_path, "scene family YAML")->capture_default_str();
  cmd->add_option("--episodes", opt->episodes, "episodes in the whole dataset")->required();
  cmd->add_option("--out", opt->out_dir, "dataset directory (created if missing)")->required();
  cmd->add_option(
      "--shard", *shard,
      "i/N: produce only shard i of N (one machine of N; see docs/generating.md for Slurm "
      "and Kubernetes)");
  cmd->add_option("--episodes-per-shard", opt->episodes_per_shard,
                  "shard size when --shard is not given")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--seed", opt->seed, "base seed; episode i uses a seed derived from it and i")
      ->capture_default_str();
  cmd->add_option("--threads", opt->threads, "worker threads (results do not depend on it)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_flag("--quiet", *quiet, "no progress bar");
  auto no_perception = std::make_shared<bool>(false);
  cmd->add_flag(
      "--no-perception", *no_perception,
      "skip the reconstruction and voxel channels (add them later with `stowsim voxelize`)");
  auto no_replay = std::make_shared<bool>(false);
  cmd->add_flag("--no-replay", *no_replay,
                "skip the physics replay of the production trajectory (replay/ group)");
  cmd->add_option("--replay-config", opt->replay_config_path,
                  "replay thresholds (default config/replay.yaml)");
  return {cmd, [opt, shard, quiet, no_perception, no_replay] {
            opt->perceive = !*no_perception;
            opt->replay = !*no_replay;
            if (!shard->empty()) ParseShard(*shard, &opt->only_shard, &opt->shard_count);
            opt->progress = !*quiet;
            sim::SetRenderThreads(1);
            const generator::DatasetSummary summary = generator::RunGenerate(*opt);
            std::printf("%s: %s", opt->out_dir.c_str(), generator::FormatSummary(summary).c_str());
            return 0;
          }};
}

Command AddInspectCommand(CLI::App& root) {
  auto dir = std::make_shared<std::string>();
  CLI::App* cmd = root.add_subcommand(
      "inspect", "Summarise a dataset: data version, strategy mix, GCU, costs, modes.");
  cmd->add_option("dataset", *dir, "dataset directory")->required();
  return {cmd, [dir] {
            std::printf("%s: %s", dir->c_str(),
                        generator::FormatSummary(generator::InspectDataset(*dir)).c_str());
            return 0;
          }};
}

Command AddExportEpisodeCommand(CLI::App& root) {
  struct Options {
    std::string data, out;
    uint64_t episode = 0;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = root.add_subcommand(
      "export-episode",
      "Write one episode's images and meshes to a folder for viewing: rgb.png, depth.png,\n"
      "mask.png, scene.json, scene.ply, blade.ply (the executed critical pose), trajectory.csv,\n"
      "affordances.csv and episode.json; depth.npy (float32 metres, exact) and camera.yaml (K,\n"
      "X_BC, the pod), with which the folder is a view `predict --rgbd` reads; for a voxelized\n"
      "dataset also reconstruction.ply (fitted walls and reconstructed objects) and voxels.png\n"
      "(O_occupy, O_object, O_blade rows; eight horizontal slices each, seen from above).");
  cmd->add_option("--data", opt->data, "dataset directory")->required();
  cmd->add_option("--episode", opt->episode, "episode index")->required();
  cmd->add_option("--out", opt->out, "output folder")->required();
  return {cmd, [opt] {
            const Episode ep = FindEpisode(opt->data, opt->episode);
            sim::RenderOutput view{ep.rgb, ep.depth, ep.mask};
            io::WriteSceneDirectory(ep.scene, view, opt->out);
            // The view alone, as `predict --rgbd` reads it (io/rgbd_view.h).
            io::WriteDepthNpy(opt->out + "/depth.npy", ep.depth);
            io::WriteRgbdCamera(opt->out, ep.scene.intrinsics, ep.scene.X_BC, ep.scene.pod);
            const BladeSpec blade = LoadBladeSpec(BladeUrdfPath());
            const TriangleMesh plate = PlateMesh(blade, ep.critical().placement);
            io::ExportPly(opt->out + "/blade.ply", {{&plate, Eigen::Vector3f(0.1f, 0.9f, 0.2f)}});
            std::ostringstream traj, aff;
            traj << "step,primitive,x,y,z,qw,qx,qy,qz,extension,critical\n";
            for (size_t i = 0; i < ep.trajectory.size(); ++i) {
              traj << i << "," << Name(ep.trajectory[i].primitive) << ","
                   << PlacementText(ep.trajectory[i].placement) << ","
                   << (static_cast<int>(i) == ep.critical_step ? 1 : 0) << "\n";
            }
            WriteTextAtomically(opt->out + "/trajectory.csv", traj.str());
            aff << "strategy,y,z,roll,extension,extension_min,extension_max,cost,mode\n";
            for (const auto& a : ep.affordances) {
              aff << Name(a.strategy) << "," << a.y << "," << a.z << "," << a.roll << ","
                  << a.extension << "," << a.extension_min << "," << a.extension_max << ","
                  << a.cost << "," << a.mode << "\n";
            }
            WriteTextAtomically(opt->out + "/affordances.csv", aff.str());
            nlohmann::json j = {{"index", ep.index},
                                {"seed", ep.seed},
                                {"strategy", Name(ep.strategy)},
                                {"critical_step", ep.critical_step},
                                {"production_cost", ep.production_cost},
                                {"affordances", ep.affordances.size()},
                                {"content_hash", ep.content_hash}};
            WriteTextAtomically(opt->out + "/episode.json", j.dump(1) + "\n");
            if (ep.perception) {
              const io::EpisodePerception& p = *ep.perception;
              std::vector<io::ColoredMesh> recon;
              for (int f = 0; f < kNumWallFaces; ++f) {
                recon.push_back({&p.walls[f], sim::Scene::WallColor(static_cast<WallFace>(f))});
              }
              for (const TriangleMesh& m : p.objects)
                recon.push_back({&m, Eigen::Vector3f(0.6f, 0.6f, 0.6f)});
              io::ExportPly(opt->out + "/reconstruction.ply", recon);
              const cv::Mat voxels = generator::VoxelChannelsImage(p);
              io::WriteImageAtomically(opt->out + "/voxels.png", voxels);
            }
            std::printf(
                "episode %llu (%s, production C_total %.2f, %zu affordances) written to %s\n",
                static_cast<unsigned long long>(ep.index), Name(ep.strategy), ep.production_cost,
                ep.affordances.size(), opt->out.c_str());
            return 0;
          }};
}

Command AddVoxelizeCommand(CLI::App& root) {
  struct Options {
    std::string data;
    bool force = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = root.add_subcommand(
      "voxelize",
      "Add perception to an existing dataset: reconstruct every episode from its stored\n"
      "observation alone (depth, mask, K, X_BC), store the fitted walls, the object meshes\n"
      "and the voxel channels (O_occupy, O_object, and O_blade of the executed critical pose).\n"
      "Each shard is rewritten atomically; shards already voxelized are skipped.");
  cmd->add_option("--data", opt->data, "dataset directory")->required();
  cmd->add_flag("--force", opt->force, "redo shards that already have perception");
  return {cmd, [opt] {
            const BladeSpec blade = LoadBladeSpec(BladeUrdfPath());
            const io::DatasetIndex dataset = io::OpenDatasets({opt->data});
            int done = 0, skipped = 0;
            for (const io::DatasetIndex::Shard& shard : dataset.shards) {
              const std::string& path = shard.path;
              io::ShardInfo info;
              std::vector<Episode> episodes = io::ReadShard(path, &info);
              bool all = true;
              for (const Episode& ep : episodes) all = all && ep.perception.has_value();
              if (all && !opt->force) {
                ++skipped;
                continue;
              }
              for (Episode& ep : episodes) {
                ep.perception = generator::Perceive(ep, blade);
                ep.content_hash = io::ContentHash(ep);
              }
              io::WriteShard(path, info, episodes);
              ++done;
              std::fprintf(stderr, "voxelize: %s (%zu episodes)\n", path.c_str(), episodes.size());
            }
            std::printf("%s: voxelized %d shard(s), %d already done\n", opt->data.c_str(), done,
                        skipped);
            return 0;
          }};
}

Command AddCostCommand(CLI::App& root) {
  struct Options {
    std::string data, scene, pose, strategy = "direct", against = "true";
    uint64_t episode = 0;
    double extension = 0;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = root.add_subcommand(
      "cost",
      "Print the static cost C_total = C_collision + C_reach (cm) of one blade placement,\n"
      "element by element (DESIGN.md §6). The scene comes from --data DIR --episode N, or\n"
      "from --scene path/to/scene.json (what `scene` and `export-episode` write).");
  cmd->add_option("--data", opt->data, "dataset directory");
  cmd->add_option("--episode", opt->episode, "episode index (with --data)");
  cmd->add_option("--scene", opt->scene, "a scene.json instead of --data/--episode");
  cmd->add_option("--pose", opt->pose, "blade root pose in B: \"x y z qw qx qy qz\"")->required();
  cmd->add_option("--extension", opt->extension, "blade extension b (m)")->required();
  cmd->add_option("--strategy", opt->strategy,
                  "one of " + NameList<validator::Strategy>(NameCase::kAny) +
                      " (wall: side margins 5 cm, no reach)")
      ->capture_default_str();
  cmd->add_option("--against", opt->against,
                  "one of " + NameList<eval::CostAgainst>() +
                      ". true: the simulator's meshes; reconstructed: the meshes perception "
                      "built from the single view (the paper's protocol; needs --data on a "
                      "voxelized dataset)")
      ->capture_default_str();
  return {
      cmd, [opt] {
        std::istringstream in(opt->pose);
        std::array<double, 7> a{};
        for (double& v : a) {
          if (!(in >> v) || !std::isfinite(v)) {
            ThrowInputError("command line", "--pose", opt->pose,
                            "must be 7 numbers x y z qw qx qy qz");
          }
        }
        const double qn = std::sqrt(a[3] * a[3] + a[4] * a[4] + a[5] * a[5] + a[6] * a[6]);
        if (std::abs(qn - 1.0) > 1e-3) {
          ThrowInputError("command line", "--pose", opt->pose, "quaternion must have unit norm");
        }
        if (!(opt->extension >= 0)) {
          ThrowInputError("command line", "--extension", std::to_string(opt->extension),
                          "must be >= 0");
        }
        const auto strategy =
            Parse<validator::Strategy>(opt->strategy, "command line", "--strategy", NameCase::kAny);
        const auto against = Parse<eval::CostAgainst>(opt->against, "command line", "--against");
        std::optional<validator::CostGeometry> geometry;
        if (!opt->scene.empty()) {
          if (against != eval::CostAgainst::kTrue) {
            ThrowInputError("command line", "--against", opt->against,
                            "needs --data (a scene.json holds no reconstruction)");
          }
          geometry = validator::CostGeometryFromScene(io::LoadSceneJson(opt->scene));
        } else if (!opt->data.empty()) {
          const Episode ep = FindEpisode(opt->data, opt->episode);
          if (against == eval::CostAgainst::kTrue) {
            geometry = validator::CostGeometryFromScene(ep.scene);
          } else if (ep.perception) {
            geometry = generator::CostGeometryFromPerception(*ep.perception, ep.scene.pod);
          } else {
            ThrowInputError(opt->data, "episode " + std::to_string(opt->episode) + ".perception",
                            "(missing)", "run `stowsim voxelize --data " + opt->data + "` first");
          }
        } else {
          ThrowInputError("command line", "--data/--scene", "(missing)",
                          "give a dataset and episode, or a scene");
        }
        const BladeSpec blade = LoadBladeSpec(BladeUrdfPath());
        BladePlacement placement;
        placement.X_BP = PoseFromArray(a);
        placement.extension = opt->extension;
        const validator::CostField field(*geometry);
        std::printf("%s", validator::FormatBreakdown(
                              validator::EvaluateCost(field, blade, placement, strategy), strategy)
                              .c_str());
        return 0;
      }};
}

}  // namespace stowsim::apps
