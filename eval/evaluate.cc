#include "eval/evaluate.h"

#include <algorithm>
#include <filesystem>
#include <optional>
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
#include "io/dataset.h"

namespace stowsim::eval {
namespace {

using io::Episode;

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

/// The datasets' shard versions together; the note on mixed versions, if any
/// (io::CheckDataVersions refuses them without allow_mixed).
std::string CheckDatasetVersions(const std::vector<internal::TestDataset>& datasets,
                                 bool allow_mixed) {
  std::vector<io::ShardVersion> versions;
  for (const internal::TestDataset& d : datasets) {
    const std::vector<io::ShardVersion> of_dataset = d.index.versions();
    versions.insert(versions.end(), of_dataset.begin(), of_dataset.end());
  }
  return io::CheckDataVersions(versions, allow_mixed);
}

/// The row of one method of the prediction files, with its source files and teacher.
EvaluatedMethod FileRow(const internal::MethodFiles& f,
                        const std::vector<io::PredictionFile>& predictions,
                        const std::vector<std::string>& sources) {
  EvaluatedMethod m;
  m.name = f.name;
  m.kind = RowKind::kFile;
  m.k = f.k;
  m.candidates = f.candidates;
  std::vector<const io::PredictionFile*> files;
  std::vector<std::string> file_sources;
  for (int i : f.file_of_dataset) {
    if (i < 0) continue;
    m.source += (m.source.empty() ? "" : ", ") + sources[i];
    files.push_back(&predictions[i]);
    file_sources.push_back(sources[i]);
  }
  internal::DescribeFileRow(files, &m);
  m.teacher = internal::TeacherOf(files, file_sources);
  return m;
}

/// The rows: built-in first, then the files' methods in order of appearance.
std::vector<EvaluatedMethod> MethodRows(const EvaluateOptions& options,
                                        const internal::MatchedFiles& matched,
                                        const std::vector<io::PredictionFile>& predictions,
                                        const std::vector<std::string>& sources) {
  std::vector<EvaluatedMethod> methods;
  if (options.production) {
    methods.push_back(
        internal::BuiltInRow(RowKind::kProduction, options.k, options.oracle_candidates));
  }
  if (options.oracle) {
    methods.push_back(internal::BuiltInRow(RowKind::kOracle, options.k, options.oracle_candidates));
  }
  for (const internal::MethodFiles& f : matched.methods)
    methods.push_back(FileRow(f, predictions, sources));
  return methods;
}

/// What scoring the datasets reads (the rows' layout, the matched files, the
/// gallery) and fills in (the evaluation, the occupancy scores, the stored
/// production outcomes).
struct Scoring {
  Scoring(const EvaluateOptions& o, const internal::MatchedFiles& m, int builtin, Evaluation* e)
      : options(o), matched(m), num_builtin(builtin), out(*e) {}

  const EvaluateOptions& options;
  const internal::MatchedFiles& matched;
  int num_builtin;  // rows [0, num_builtin) are built in, the others are the files' methods
  int num_methods = 0;
  Evaluation& out;
  std::vector<std::vector<bool>> occupancy_file;  // [row][dataset]: the row's file gives it
  std::optional<internal::OccupancyScores> occupancy;
  const std::vector<uint8_t> no_occupancy = std::vector<uint8_t>(kVoxelCount, 0);  // a miss
  int gallery_row = -1;
  std::vector<EpisodeKey> gallery_keys;
  std::vector<std::optional<bool>> production_failed;  // per scene, from the stored outcome

  bool InGallery(const EpisodeKey& key) const {
    return std::find(gallery_keys.begin(), gallery_keys.end(), key) != gallery_keys.end();
  }
};

/// Blade occupancy: which file rows give it for which dataset.
void FindBladeOccupancy(const std::vector<io::PredictionFile>& predictions, size_t num_datasets,
                        Scoring* s) {
  s->occupancy_file.assign(s->num_methods, std::vector<bool>(num_datasets, false));
  std::vector<bool> gives_occupancy(s->num_methods, false);
  for (size_t f = 0; f < s->matched.methods.size(); ++f) {
    for (size_t d = 0; d < num_datasets; ++d) {
      const int file = s->matched.methods[f].file_of_dataset[d];
      if (file >= 0 && io::HasBladeOccupancy(predictions[file])) {
        s->occupancy_file[s->num_builtin + f][d] = true;
        gives_occupancy[s->num_builtin + f] = true;
      }
    }
  }
  s->occupancy.emplace(gives_occupancy, internal::TeacherRows(s->out.methods));
}

/// Appends one scored episode of dataset `d`: its scene, its rows' values, its
/// occupancy scores and, if it is one, its gallery scene.
void AddScoredEpisode(const Episode& ep, int d, const internal::TestDataset& ds,
                      const std::vector<internal::ScoredRow>& rows,
                      const internal::EpisodeResult& result, Scoring* s) {
  Evaluation& out = s->out;
  out.scenes.push_back(
      {d, ep.index, ds.family, ep.strategy, ep.scene.gcu, static_cast<int>(ep.scene.items.size())});
  s->production_failed.push_back(ep.replay ? std::optional<bool>(!ep.replay->success())
                                           : std::nullopt);
  for (int m = 0; m < s->num_methods; ++m) {
    for (int g = 0; g < kNumCostAgainst; ++g)
      out.methods[m].scenes[g].push_back(result.methods[m][g]);
  }
  std::vector<const std::vector<uint8_t>*> grids(s->num_methods, nullptr);
  for (int m = s->num_builtin; m < s->num_methods; ++m) {
    if (!s->occupancy_file[m][d]) continue;
    const auto it = rows[m].predictions->find(ep.index);
    grids[m] = it != rows[m].predictions->end() ? &it->second->blade_occupancy : &s->no_occupancy;
  }
  s->occupancy->Add(grids, ep.perception->blade);
  if (s->InGallery({d, ep.index})) {
    out.gallery.push_back(
        MakeGalleryScene(ep, ds.dir, out.methods[s->gallery_row].name, result.gallery_blades));
  }
}

/// Scores dataset `d`'s episodes, shard by shard, on options.threads workers
/// (results in episode order, whatever the thread count).
void ScoreDataset(size_t d, const internal::TestDataset& ds, ProgressBar* bar, Scoring* s) {
  const EvaluateOptions& options = s->options;
  bar->Reset("evaluate " + ds.dir, ds.episodes.size());
  std::vector<internal::ScoredRow> rows;
  for (const EvaluatedMethod& m : s->out.methods) rows.push_back({m.kind, m.name, nullptr});
  for (size_t f = 0; f < s->matched.methods.size(); ++f) {
    const int file = s->matched.methods[f].file_of_dataset[d];
    if (file >= 0) rows[s->num_builtin + f].predictions = &s->matched.lookup[file];
  }
  for (const io::DatasetIndex::Shard& shard : ds.index.shards) {
    const std::vector<Episode> episodes = io::ReadShard(shard.path);
    CheckPerception(episodes, shard.path, ds.dir);
    std::vector<internal::EpisodeResult> results(episodes.size());
    ParallelFor(episodes.size(), options.threads, [&](size_t i, int /*worker*/) {
      const EpisodeKey key{static_cast<int>(d), episodes[i].index};
      results[i] = internal::ScoreEpisode(
          episodes[i], key, rows, s->InGallery(key) ? s->gallery_row : -1, s->out.blade, options);
      bar->Advance();
    });
    for (size_t i = 0; i < episodes.size(); ++i)
      AddScoredEpisode(episodes[i], static_cast<int>(d), ds, rows, results[i], s);
  }
  bar->Finish();
}

}  // namespace

Evaluation Evaluate(const EvaluateOptions& options,
                    const std::vector<io::PredictionFile>& predictions,
                    const std::vector<std::string>& sources) {
  CheckOptions(options, predictions.size(), sources.size());
  std::vector<internal::TestDataset> datasets;
  for (const std::string& dir : options.data_dirs)
    datasets.push_back(internal::OpenTestDataset(dir));
  const std::string mixed = CheckDatasetVersions(datasets, options.allow_mixed_versions);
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
  out.methods = MethodRows(options, matched, predictions, sources);
  const int num_builtin = static_cast<int>(out.methods.size() - matched.methods.size());

  Scoring s(options, matched, num_builtin, &out);
  s.num_methods = static_cast<int>(out.methods.size());
  FindBladeOccupancy(predictions, datasets.size(), &s);
  // Gallery blades come from the first file's method, else Oracle, else Production.
  s.gallery_row = s.num_methods > s.num_builtin ? s.num_builtin : s.num_methods - 1;
  if (s.gallery_row >= 0) s.gallery_keys = internal::GalleryKeys(datasets, options.gallery);

  // Scenes in dataset order, then episode order; one bar per dataset: scoring
  // with replay runs for minutes on a large one.
  ProgressBar bar("evaluate", "episodes", 0, options.progress);
  for (size_t d = 0; d < datasets.size(); ++d) ScoreDataset(d, datasets[d], &bar, &s);
  s.occupancy->MoveInto(&out.methods);
  out.splits = internal::MakeSplits(out.scenes, s.production_failed, options.challenging);
  AddBootstrapIntervals(&out, options.bootstrap, options.bootstrap_seed, options.threads);
  return out;
}

OptionChecks CheckEvaluateOptions(const EvaluateOptions& options) {
  OptionChecks checks;
  checks.Require(!options.data_dirs.empty(), "--data", "(none)", "give at least one test dataset");
  checks.Require(options.k >= 1 && options.k <= 100, "--k", options.k, "must be in [1, 100]");
  checks.Require(options.threads >= 1, "--threads", options.threads, "must be >= 1");
  checks.Require(options.gallery >= 0, "--gallery", options.gallery, "must be >= 0");
  checks.Require(options.bootstrap >= 0 && options.bootstrap <= 100000, "--bootstrap",
                 options.bootstrap, "must be in [0, 100000] (0: no intervals)");
  return checks;
}

LabelledPath SplitLabel(const std::string& pred) {
  const size_t eq = pred.find('=');
  if (eq == std::string::npos || std::filesystem::exists(pred)) return {"", pred};
  LabelledPath p{pred.substr(0, eq), pred.substr(eq + 1)};
  if (p.label.empty() || p.path.empty()) {
    ThrowInputError("command line", "--pred", pred,
                    "must be FILE or LABEL=FILE with a non-empty label and file");
  }
  return p;
}

std::vector<io::PredictionFile> ReadLabelledPredictions(const std::vector<std::string>& preds,
                                                        std::vector<std::string>* paths) {
  std::vector<io::PredictionFile> files;
  for (const std::string& pred : preds) {
    const LabelledPath p = SplitLabel(pred);
    paths->push_back(p.path);
    files.push_back(io::ReadPredictions(p.path));
    if (!p.label.empty()) files.back().method = p.label;
  }
  return files;
}

}  // namespace stowsim::eval
