#include "io/predictions.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/voxel_grid.h"
#include "io/internal/hdf5_file.h"

namespace stowsim::io {
namespace {

using internal::Hdf5Error;
using internal::Hdf5Session;
using internal::Node;
using internal::Storage;

constexpr char kFormat[] = "stowsim-predictions";
constexpr char kOccupancy[] = "blade_occupancy";
/// One gzip-compressed chunk per episode: a blade grid is almost all zeros, so
/// it shrinks to a small fraction of its 32 KiB, and h5py reads one episode's
/// grid without decompressing the others.
constexpr Storage kOccupancyStorage{true, 4, false, 1};

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

/// Checks one placement list; throws InputError naming file, episode and field.
void CheckList(const std::string& file, uint64_t episode, const std::string& list,
               const std::vector<PredictedPlacement>& placements) {
  const std::string where = "episode " + std::to_string(episode) + " " + list;
  for (size_t i = 0; i < placements.size(); ++i) {
    const PredictedPlacement& p = placements[i];
    const std::string at = where + "[" + std::to_string(i) + "]";
    const std::array<double, 7> pose = PoseToArray(p.placement.X_BP);
    for (int j = 0; j < 7; ++j) {
      if (!std::isfinite(pose[j]))
        ThrowInputError(file, at + ".pose[" + std::to_string(j) + "]", Number(pose[j]),
                        "must be finite");
    }
    if (!std::isfinite(p.placement.extension))
      ThrowInputError(file, at + ".extension", Number(p.placement.extension), "must be finite");
    if (p.placement.extension < 0)
      ThrowInputError(file, at + ".extension", Number(p.placement.extension), "must be >= 0 (m)");
    if (!std::isfinite(p.score))
      ThrowInputError(file, at + ".score", Number(p.score), "must be finite");
  }
}

/// Refuses an inference time that is not a finite number >= 0 (ms). In memory
/// NaN means unknown; in a file an unknown time is an absent attribute.
void CheckInferenceMs(const std::string& file, double ms) {
  if (!std::isfinite(ms)) {
    ThrowInputError(file, "inference_ms", Number(ms),
                    "must be finite (ms); leave the attribute out when unknown");
  }
  if (ms < 0) ThrowInputError(file, "inference_ms", Number(ms), "must be >= 0 (ms)");
}

/// Checks the episodes' blade occupancy: every episode has kVoxelCount values
/// of 0 or 1, or no episode has any.
void CheckOccupancy(const std::string& file, const PredictionFile& f) {
  const EpisodePrediction* with = nullptr;     // the first episode with occupancy
  const EpisodePrediction* without = nullptr;  // the first without
  for (const EpisodePrediction& e : f.episodes) {
    const std::string field = "episode " + std::to_string(e.episode) + " " + kOccupancy;
    if (e.blade_occupancy.empty()) {
      if (without == nullptr) without = &e;
      continue;
    }
    if (with == nullptr) with = &e;
    if (e.blade_occupancy.size() != static_cast<size_t>(kVoxelCount)) {
      ThrowInputError(file, field, std::to_string(e.blade_occupancy.size()) + " values",
                      "must hold " + std::to_string(kVoxelCount) +
                          " (32 x 32 x 32 voxels, core/voxel_grid.h) or be empty");
    }
    for (int v = 0; v < kVoxelCount; ++v) {
      if (e.blade_occupancy[v] > 1) {
        const int ix = v / (kVoxels * kVoxels), iy = (v / kVoxels) % kVoxels, iz = v % kVoxels;
        ThrowInputError(file,
                        field + "[" + std::to_string(ix) + ", " + std::to_string(iy) + ", " +
                            std::to_string(iz) + "]",
                        std::to_string(e.blade_occupancy[v]),
                        "must be 0 or 1 (O_blade thresholded at 0.5)");
      }
    }
  }
  if (with != nullptr && without != nullptr) {
    ThrowInputError(file, "episode " + std::to_string(without->episode) + " " + kOccupancy,
                    "(empty)",
                    "every episode needs one when any has one (episode " +
                        std::to_string(with->episode) + " has); give all episodes or none");
  }
}

/// k in [1, kMaxPredictionK], candidates in [0, kMaxPredictionCandidates].
void CheckWidths(const std::string& file, int64_t k, int64_t candidates) {
  if (k < 1 || k > kMaxPredictionK) {
    ThrowInputError(file, "k", std::to_string(k),
                    "must be in [1, " + std::to_string(kMaxPredictionK) + "]");
  }
  if (candidates < 0 || candidates > kMaxPredictionCandidates) {
    ThrowInputError(file, "candidates", std::to_string(candidates),
                    "must be in [0, " + std::to_string(kMaxPredictionCandidates) + "]");
  }
}

/// Validates the rules of ReadPredictions on an in-memory file (quaternion
/// norms are checked on the stored numbers while reading; in memory a pose is
/// an Isometry3d).
void Validate(const std::string& file, const PredictionFile& f) {
  CheckWidths(file, f.k, f.candidates);
  if (!std::isnan(f.inference_ms)) CheckInferenceMs(file, f.inference_ms);
  if (!f.teacher.empty() && f.teacher == f.method) {
    ThrowInputError(file, "teacher", "\"" + f.teacher + "\"",
                    "must name another method than the file's own (the student's teacher)");
  }
  CheckOccupancy(file, f);
  for (size_t i = 0; i < f.episodes.size(); ++i) {
    const EpisodePrediction& e = f.episodes[i];
    if (i > 0 && e.episode == f.episodes[i - 1].episode) {
      ThrowInputError(file, "episode", std::to_string(e.episode),
                      "appears twice (entries " + std::to_string(i - 1) + " and " +
                          std::to_string(i) + "); each episode may appear once");
    }
    if (i > 0 && e.episode < f.episodes[i - 1].episode) {
      ThrowInputError(file, "episode", std::to_string(e.episode),
                      "entries must be sorted by episode index (follows " +
                          std::to_string(f.episodes[i - 1].episode) + ")");
    }
    if (static_cast<int>(e.top_k.size()) > f.k) {
      ThrowInputError(file, "episode " + std::to_string(e.episode) + " top_k_count",
                      std::to_string(e.top_k.size()), "must be <= k = " + std::to_string(f.k));
    }
    if (static_cast<int>(e.candidates.size()) > f.candidates) {
      ThrowInputError(file, "episode " + std::to_string(e.episode) + " candidate_count",
                      std::to_string(e.candidates.size()),
                      "must be <= candidates = " + std::to_string(f.candidates));
    }
    CheckList(file, e.episode, "top_k", e.top_k);
    CheckList(file, e.episode, "candidate", e.candidates);
  }
}

/// Column arrays of one list over all episodes, padded to `width` rows.
struct Columns {
  std::vector<int32_t> count;
  std::vector<double> pose, extension, score;
};

Columns Pack(const PredictionFile& f, bool top, int width) {
  Columns c;
  const size_t n = f.episodes.size();
  c.pose.assign(n * width * 7, 0.0);
  c.extension.assign(n * width, 0.0);
  c.score.assign(n * width, 0.0);
  for (size_t e = 0; e < n; ++e) {
    const auto& list = top ? f.episodes[e].top_k : f.episodes[e].candidates;
    c.count.push_back(static_cast<int32_t>(list.size()));
    for (size_t i = 0; i < list.size(); ++i) {
      const std::array<double, 7> a = PoseToArray(list[i].placement.X_BP);
      for (int j = 0; j < 7; ++j) c.pose[(e * width + i) * 7 + j] = a[j];
      c.extension[e * width + i] = list[i].placement.extension;
      c.score[e * width + i] = list[i].score;
    }
  }
  return c;
}

void WriteColumns(const Node& root, const std::string& prefix, const Columns& c, size_t n,
                  int width) {
  const hsize_t e = n, w = static_cast<hsize_t>(width);
  root.WriteArray(prefix + "_count", {e}, c.count.data());
  root.WriteArray(prefix + "_pose", {e, w, 7}, c.pose.data());
  root.WriteArray(prefix + "_extension", {e, w}, c.extension.data());
  root.WriteArray(prefix + "_score", {e, w}, c.score.data());
}

void ExpectDims(const std::string& file, const std::string& name, const std::vector<hsize_t>& dims,
                const std::vector<hsize_t>& want, const std::string& rule) {
  if (dims != want) {
    std::string got;
    for (size_t i = 0; i < dims.size(); ++i) got += (i ? " x " : "") + std::to_string(dims[i]);
    ThrowInputError(file, name, "shape " + (got.empty() ? std::string("scalar") : got), rule);
  }
}

void ReadList(const std::string& file, const Node& root, const std::string& prefix, size_t n,
              int width, const std::vector<uint64_t>& episodes,
              std::vector<std::vector<PredictedPlacement>>* out) {
  std::vector<hsize_t> dims;
  const auto count = root.ReadArray<int32_t>(prefix + "_count", &dims);
  ExpectDims(file, prefix + "_count", dims, {n}, "must hold one count per episode");
  const auto pose = root.ReadArray<double>(prefix + "_pose", &dims);
  ExpectDims(file, prefix + "_pose", dims, {n, static_cast<hsize_t>(width), 7},
             "must be episodes x " + std::to_string(width) + " x 7");
  const auto ext = root.ReadArray<double>(prefix + "_extension", &dims);
  ExpectDims(file, prefix + "_extension", dims, {n, static_cast<hsize_t>(width)},
             "must be episodes x " + std::to_string(width));
  const auto score = root.ReadArray<double>(prefix + "_score", &dims);
  ExpectDims(file, prefix + "_score", dims, {n, static_cast<hsize_t>(width)},
             "must be episodes x " + std::to_string(width));
  const std::string list = prefix == "top_k" ? "top_k" : "candidate";
  out->assign(n, {});
  for (size_t e = 0; e < n; ++e) {
    const std::string where = "episode " + std::to_string(episodes[e]) + " ";
    if (count[e] < 0 || count[e] > width) {
      ThrowInputError(file, where + prefix + "_count", std::to_string(count[e]),
                      "must be in [0, " + std::to_string(width) + "] (the file's " +
                          (prefix == "top_k" ? std::string("k") : std::string("candidates")) + ")");
    }
    for (int i = 0; i < count[e]; ++i) {
      const std::string at = where + list + "[" + std::to_string(i) + "]";
      std::array<double, 7> a;
      for (int j = 0; j < 7; ++j) {
        a[j] = pose[(e * width + i) * 7 + j];
        if (!std::isfinite(a[j]))
          ThrowInputError(file, at + ".pose[" + std::to_string(j) + "]", Number(a[j]),
                          "must be finite");
      }
      const double norm = std::sqrt(a[3] * a[3] + a[4] * a[4] + a[5] * a[5] + a[6] * a[6]);
      if (std::abs(norm - 1) > 1e-3) {
        ThrowInputError(file, at + ".pose[3:7]", "quaternion of norm " + Number(norm),
                        "must be a unit quaternion [qw, qx, qy, qz] (norm within 1e-3 of 1)");
      }
      PredictedPlacement p;
      p.placement.X_BP = PoseFromArray(a);
      p.placement.extension = ext[e * width + i];
      p.score = score[e * width + i];
      (*out)[e].push_back(p);
    }
  }
}

/// The optional root attributes `inputs`, `teacher` and `inference_ms`:
/// absent reads as unknown ("", "" and NaN); present, they must be strings and
/// a finite number >= 0.
void ReadOptionalAttributes(const std::string& file, const Node& root, PredictionFile* f) {
  try {
    if (root.HasAttribute("inputs")) f->inputs = root.StringAttribute("inputs");
  } catch (const Hdf5Error& e) {
    ThrowInputError(file, "inputs", e.what(), "must be a string, or absent when unknown");
  }
  try {
    if (root.HasAttribute("teacher")) f->teacher = root.StringAttribute("teacher");
  } catch (const Hdf5Error& e) {
    ThrowInputError(file, "teacher", e.what(),
                    "must be a string (the teacher's method name), or absent when the method "
                    "is not a distilled student");
  }
  if (!root.HasAttribute("inference_ms")) return;
  try {
    f->inference_ms = root.Attribute<double>("inference_ms");
  } catch (const Hdf5Error& e) {
    ThrowInputError(file, "inference_ms", e.what(),
                    "must be one number (ms), or absent when unknown");
  }
  CheckInferenceMs(file, f->inference_ms);
}

/// The optional `blade_occupancy` dataset (E x 32 x 32 x 32 uint8) split into
/// the episodes; absent, every episode's occupancy stays empty. Values are
/// checked by Validate.
void ReadOccupancy(const std::string& file, const Node& root, std::vector<EpisodePrediction>* eps) {
  if (!root.Has(kOccupancy)) return;
  std::vector<hsize_t> dims;
  const std::vector<uint8_t> all = root.ReadArray<uint8_t>(kOccupancy, &dims);
  const hsize_t g = kVoxels;
  ExpectDims(file, kOccupancy, dims, {eps->size(), g, g, g},
             "must be episodes (" + std::to_string(eps->size()) +
                 ") x 32 x 32 x 32: one voxel grid per episode (core/voxel_grid.h)");
  for (size_t e = 0; e < eps->size(); ++e) {
    (*eps)[e].blade_occupancy.assign(all.begin() + e * kVoxelCount,
                                     all.begin() + (e + 1) * kVoxelCount);
  }
}

}  // namespace

bool HasBladeOccupancy(const PredictionFile& predictions) {
  return !predictions.episodes.empty() && !predictions.episodes.front().blade_occupancy.empty();
}

void WritePredictions(const std::string& path, const PredictionFile& predictions) {
  try {
    Validate(path, predictions);
  } catch (const InputError& e) {
    throw std::invalid_argument(std::string("WritePredictions: ") + e.what());
  }
  const size_t n = predictions.episodes.size();
  const Columns top = Pack(predictions, true, predictions.k);
  const Columns cand = Pack(predictions, false, predictions.candidates);
  std::vector<uint64_t> episodes;
  std::vector<std::string> hashes;
  for (const EpisodePrediction& e : predictions.episodes) {
    episodes.push_back(e.episode);
    hashes.push_back(e.content_hash);
  }
  std::vector<uint8_t> occupancy;  // episodes x kVoxelCount, when the file has it
  if (HasBladeOccupancy(predictions)) {
    occupancy.reserve(n * kVoxelCount);
    for (const EpisodePrediction& e : predictions.episodes) {
      occupancy.insert(occupancy.end(), e.blade_occupancy.begin(), e.blade_occupancy.end());
    }
  }
  internal::WriteFileAtomically(path, [&](Node& root) {
    root.SetAttribute("format", kFormat);
    root.SetAttribute("stowsim_schema_version", static_cast<int32_t>(kPredictionSchemaVersion));
    root.SetAttribute("method", predictions.method);
    root.SetAttribute("dataset", predictions.dataset);
    if (!predictions.inputs.empty()) root.SetAttribute("inputs", predictions.inputs);
    if (!std::isnan(predictions.inference_ms))
      root.SetAttribute("inference_ms", predictions.inference_ms);
    if (!predictions.teacher.empty()) root.SetAttribute("teacher", predictions.teacher);
    root.SetAttribute("k", static_cast<int32_t>(predictions.k));
    root.SetAttribute("candidates", static_cast<int32_t>(predictions.candidates));
    root.WriteArray("episode", {static_cast<hsize_t>(n)}, episodes.data());
    root.WriteStrings("content_hash", hashes);
    WriteColumns(root, "top_k", top, n, predictions.k);
    WriteColumns(root, "candidate", cand, n, predictions.candidates);
    if (HasBladeOccupancy(predictions)) {
      const hsize_t g = kVoxels;
      root.WriteArray(kOccupancy, {static_cast<hsize_t>(n), g, g, g}, occupancy.data(),
                      kOccupancyStorage);
    }
  });
}

PredictionFile ReadPredictions(const std::string& path) {
  Hdf5Session session;
  try {
    const Node root = Node::OpenFile(path);
    if (!root.HasAttribute("format") || root.StringAttribute("format") != kFormat) {
      ThrowInputError(
          path, "format",
          root.HasAttribute("format") ? "\"" + root.StringAttribute("format") + "\"" : "(missing)",
          "not a prediction file: the root attribute must be \"" + std::string(kFormat) + "\"");
    }
    const int64_t version = root.HasAttribute("stowsim_schema_version")
                                ? root.Attribute<int64_t>("stowsim_schema_version")
                                : -1;
    if (version != kPredictionSchemaVersion) {
      ThrowInputError(path, "stowsim_schema_version",
                      version < 0 ? "(missing)" : std::to_string(version),
                      "this stowsim reads prediction schema version " +
                          std::to_string(kPredictionSchemaVersion));
    }
    PredictionFile f;
    f.method = root.StringAttribute("method");
    f.dataset = root.HasAttribute("dataset") ? root.StringAttribute("dataset") : "";
    ReadOptionalAttributes(path, root, &f);
    const int64_t k = root.Attribute<int64_t>("k");
    const int64_t candidates = root.Attribute<int64_t>("candidates");
    CheckWidths(path, k, candidates);
    f.k = static_cast<int>(k);
    f.candidates = static_cast<int>(candidates);
    std::vector<hsize_t> dims;
    const std::vector<uint64_t> episodes = root.ReadArray<uint64_t>("episode", &dims);
    if (dims.size() != 1) ExpectDims(path, "episode", dims, {episodes.size()}, "must be 1-D");
    const size_t n = episodes.size();
    const std::vector<std::string> hashes = root.ReadStrings("content_hash");
    if (hashes.size() != n) {
      ThrowInputError(path, "content_hash", std::to_string(hashes.size()) + " entries",
                      "must hold one string per episode (" + std::to_string(n) + ")");
    }
    std::vector<std::vector<PredictedPlacement>> top, cand;
    ReadList(path, root, "top_k", n, f.k, episodes, &top);
    ReadList(path, root, "candidate", n, f.candidates, episodes, &cand);
    for (size_t e = 0; e < n; ++e) {
      EpisodePrediction ep;
      ep.episode = episodes[e];
      ep.content_hash = hashes[e];
      ep.top_k = std::move(top[e]);
      ep.candidates = std::move(cand[e]);
      f.episodes.push_back(std::move(ep));
    }
    ReadOccupancy(path, root, &f.episodes);
    Validate(path, f);
    return f;
  } catch (const Hdf5Error& e) {
    ThrowInputError(path, e.object(), e.what(),
                    e.object() == "file" ? "must be a complete stowsim prediction file (HDF5)"
                                         : "must be present and readable in a prediction file");
  }
}

}  // namespace stowsim::io
