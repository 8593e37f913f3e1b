#include "eval/evaluate.h"

#include <algorithm>
#include <stdexcept>

#include "core/errors.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "core/share_dir.h"
#include "core/voxel_grid.h"
#include "eval/internal/distillation.h"
#include "eval/internal/matching.h"
#include "eval/internal/rows.h"
#include "eval/internal/scoring.h"
#include "eval/internal/splits.h"
#include "generator/dataset.h"
#include "sim/scene_config.h"

namespace stowsim::eval {
namespace {

using generator::Episode;

void CheckOptions(const EvaluateOptions& options, size_t predictions, size_t sources) {
  CheckEvaluateOptions(options).ThrowInputErrorIfAny(kCommandLine);
  if (predictions != sources) {
    throw std::invalid_argument("Evaluate: predictions and sources differ in length");
  }
}

/// Refuses a shard with an episode that has no perception (before any scoring).
void CheckPerception(const std::vector<Episode>& episodes, const std::string& shard,
                     const std::string& dir) {
  for (const Episode& ep : episodes) {
    if (!ep.perception) {
      ThrowInputError(shard, internal::EpisodeField(ep.index, "perception"), "(missing)",
                      "the paper's protocol scores against the reconstruction; run `stowsim "
                      "voxelize --data " +
                          dir + "` first");
    }
  }
}

GalleryScene MakeGalleryScene(const Episode& ep, const std::string& dir, const std::string& method,
                              std::vector<GalleryBlade> blades) {
  GalleryScene gs;
  gs.title = dir + " episode " + std::to_string(ep.index);
  gs.strategy = ep.strategy;
  gs.gcu = ep.scene.gcu;
  gs.rgb = ep.rgb.clone();
  gs.intrinsics = ep.scene.intrinsics;
  gs.X_BC = ep.scene.X_BC;
  for (const TriangleMesh& w : ep.perception->walls) gs.reconstruction.push_back(w);
  for (const TriangleMesh& o : ep.perception->objects) gs.reconstruction.push_back(o);
  gs.method = method;
  gs.blades = std::move(blades);
  return gs;
}

}  // namespace

Evaluation Evaluate(const EvaluateOptions& options,
                    const std::vector<generator::PredictionFile>& predictions,
                    const std::vector<std::string>& sources) {
  CheckOptions(options, predictions.size(), sources.size());
  std::vector<internal::TestDataset> datasets;
  for (const std::string& dir : options.data_dirs)
    datasets.push_back(internal::OpenTestDataset(dir));
  std::vector<generator::ShardVersion> versions;
  for (const internal::TestDataset& d : datasets) {
    const std::vector<generator::ShardVersion> of_dataset = d.index.versions();
    versions.insert(versions.end(), of_dataset.begin(), of_dataset.end());
  }
  const std::string mixed = generator::CheckDataVersions(versions, options.allow_mixed_versions);
  const internal::MatchedFiles matched =
      internal::MatchFiles(predictions, sources, datasets, options.k);

  Evaluation out;
  out.blade = LoadBladeSpec(BladeUrdfPath());
  for (const internal::TestDataset& d : datasets) out.datasets.push_back(d.dir);
  if (!mixed.empty()) out.notes.push_back(mixed);
  for (std::string& note :
       internal::CheckMissing(matched, sources, datasets, options.allow_missing)) {
    out.notes.push_back(std::move(note));
  }

  // Rows: built-in first, then the files' methods in order of appearance.
  if (options.production) {
    out.methods.push_back(
        internal::BuiltInRow(RowKind::kProduction, options.k, options.oracle_candidates));
  }
  if (options.oracle) {
    out.methods.push_back(
        internal::BuiltInRow(RowKind::kOracle, options.k, options.oracle_candidates));
  }
  const int num_builtin = static_cast<int>(out.methods.size());
  for (const internal::MethodFiles& f : matched.methods) {
    EvaluatedMethod m;
    m.name = f.name;
    m.kind = RowKind::kFile;
    m.k = f.k;
    m.candidates = f.candidates;
    std::vector<const generator::PredictionFile*> files;
    std::vector<std::string> file_sources;
    for (int i : f.file_of_dataset) {
      if (i < 0) continue;
      m.source += (m.source.empty() ? "" : ", ") + sources[i];
      files.push_back(&predictions[i]);
      file_sources.push_back(sources[i]);
    }
    internal::DescribeFileRow(files, &m);
    m.teacher = internal::TeacherOf(files, file_sources);
    out.methods.push_back(m);
  }
  const int num_methods = static_cast<int>(out.methods.size());
  // Blade occupancy: which file rows give it for which dataset.
  std::vector<std::vector<bool>> occupancy_file(num_methods,
                                                std::vector<bool>(datasets.size(), false));
  std::vector<bool> gives_occupancy(num_methods, false);
  for (size_t f = 0; f < matched.methods.size(); ++f) {
    for (size_t d = 0; d < datasets.size(); ++d) {
      const int file = matched.methods[f].file_of_dataset[d];
      if (file >= 0 && generator::HasBladeOccupancy(predictions[file])) {
        occupancy_file[num_builtin + f][d] = true;
        gives_occupancy[num_builtin + f] = true;
      }
    }
  }
  internal::OccupancyScores occupancy(gives_occupancy, internal::TeacherRows(out.methods));
  const std::vector<uint8_t> no_occupancy(kVoxelCount, 0);  // an episode a file misses
  // Gallery blades come from the first file's method, else Oracle, else Production.
  const int gallery_row = num_methods > num_builtin ? num_builtin : num_methods - 1;
  const std::vector<EpisodeKey> gallery_keys =
      gallery_row >= 0 ? internal::GalleryKeys(datasets, options.gallery)
                       : std::vector<EpisodeKey>();
  const auto in_gallery = [&gallery_keys](const EpisodeKey& key) {
    return std::find(gallery_keys.begin(), gallery_keys.end(), key) != gallery_keys.end();
  };

  // Scenes in dataset order, then episode order.
  std::vector<std::optional<bool>> production_failed;  ///< per scene, from the stored outcome
  // One bar per dataset: scoring with replay runs for minutes on a large one.
  ProgressBar bar("evaluate", "episodes", 0, options.progress);
  for (size_t d = 0; d < datasets.size(); ++d) {
    const internal::TestDataset& ds = datasets[d];
    bar.Reset("evaluate " + ds.dir, ds.episodes.size());
    std::vector<internal::ScoredRow> rows;
    for (const EvaluatedMethod& m : out.methods) rows.push_back({m.kind, m.name, nullptr});
    for (size_t f = 0; f < matched.methods.size(); ++f) {
      const int file = matched.methods[f].file_of_dataset[d];
      if (file >= 0) rows[num_builtin + f].predictions = &matched.lookup[file];
    }
    for (const generator::DatasetIndex::Shard& shard : ds.index.shards) {
      const std::vector<Episode> episodes = generator::ReadShard(shard.path);
      CheckPerception(episodes, shard.path, ds.dir);
      std::vector<internal::EpisodeResult> results(episodes.size());
      ParallelFor(episodes.size(), options.threads, [&](size_t i, int /*worker*/) {
        const EpisodeKey key{static_cast<int>(d), episodes[i].index};
        results[i] = internal::ScoreEpisode(episodes[i], key, rows,
                                            in_gallery(key) ? gallery_row : -1, out.blade, options);
        bar.Advance();
      });
      for (size_t i = 0; i < episodes.size(); ++i) {
        const Episode& ep = episodes[i];
        out.scenes.push_back({static_cast<int>(d), ep.index, ds.family, ep.strategy, ep.scene.gcu,
                              static_cast<int>(ep.scene.items.size())});
        production_failed.push_back(ep.replay ? std::optional<bool>(!ep.replay->success())
                                              : std::nullopt);
        for (int m = 0; m < num_methods; ++m) {
          for (int g = 0; g < kNumCostAgainst; ++g) {
            out.methods[m].scenes[g].push_back(results[i].methods[m][g]);
          }
        }
        std::vector<const std::vector<uint8_t>*> grids(num_methods, nullptr);
        for (int m = num_builtin; m < num_methods; ++m) {
          if (!occupancy_file[m][d]) continue;
          const auto it = rows[m].predictions->find(ep.index);
          grids[m] =
              it != rows[m].predictions->end() ? &it->second->blade_occupancy : &no_occupancy;
        }
        occupancy.Add(grids, ep.perception->blade);
        if (in_gallery({static_cast<int>(d), ep.index})) {
          out.gallery.push_back(MakeGalleryScene(ep, ds.dir, out.methods[gallery_row].name,
                                                 results[i].gallery_blades));
        }
      }
    }
    bar.Finish();
  }
  occupancy.MoveInto(&out.methods);
  out.splits = internal::MakeSplits(out.scenes, production_failed, options.challenging);
  return out;
}

OptionChecks CheckEvaluateOptions(const EvaluateOptions& options) {
  OptionChecks checks;
  checks.Require(!options.data_dirs.empty(), "--data", "(none)", "give at least one test dataset");
  checks.Require(options.k >= 1 && options.k <= 100, "--k", options.k, "must be in [1, 100]");
  checks.Require(options.threads >= 1, "--threads", options.threads, "must be >= 1");
  checks.Require(options.gallery >= 0, "--gallery", options.gallery, "must be >= 0");
  return checks;
}

}  // namespace stowsim::eval
