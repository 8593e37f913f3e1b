#pragma once
/// @file Episodes on disk: HDF5 shards (DESIGN.md §7; schema in docs/dataset.md).
///
/// One file per shard, `shard-00003-of-00016.h5`, readable with h5py without
/// stowsim. A shard is written under a temporary name and renamed when
/// complete, so a killed run leaves no file that looks complete.
///
/// Which function to use:
///  - writing: WriteShard for a shard held whole in memory (voxelize),
///    ShardWriter to write one episode by episode (generate);
///  - a dataset directory, or several: OpenDatasets, the one index every
///    reader starts from (the CLI's commands, the evaluation, the trainer,
///    the Python package). It refuses a missing directory and one without a
///    complete shard, in the same words for every caller, and holds each
///    shard's path, attributes and episode summaries. Then, per shard:
///  - whole episodes (images, scene, meshes, affordances, replay outcome):
///    ReadShard (evaluate, replay, export-episode, cost, export-coco,
///    voxelize, stowsim.open_dataset);
///  - a model's inputs (images and/or voxels, the production label, the
///    camera): ReadShardInputs for a shard, ReadEpisodeInputs for one of its
///    episodes (predict, train, stowsim.torch);
///  - the voxel channels alone: ReadShardVoxels;
///  - the small per-episode fields: ReadShardSummary, which OpenDatasets has
///    already read; call it only for one shard file outside an index (generate
///    checking a shard it would skip on a rerun);
///  - the shard file names without reading the files: ListShards, for code
///    that changes shards a reader would refuse (tests setting attributes).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/blade.h"
#include "core/camera.h"
#include "core/version.h"
#include "io/episode.h"

namespace stowsim::io {

/// The layout of a shard file (docs/dataset.md); readers refuse any other.
constexpr int kDatasetSchemaVersion = 1;

/// What the simulator put into a shard, as opposed to how the file is laid out
/// (kDatasetSchemaVersion): raised when the scene families, the production
/// policy or the perception settings change what episodes look like, so that
/// data made before and after is not mixed silently (CheckDataVersions).
///   1  every shard written before 2026-12-24 (shards without the attribute);
///   2  the calibrated scene families, policy and perception (docs/generating.md,
///      Calibration), first round (2026-12-24, commit a02a630);
///   3  the second round: the policy's Wall lines and thresholds and the
///      high_clutter Corner threshold (docs/generating.md, Calibration);
///   4  the third round: high_clutter's gaps drawn once per pod, taller, and
///      its Corner and Direct poses (default episodes are those of version 3).
/// Stored as the shard root attribute `data_version`; readers refuse a value
/// below 1 or above this one.
constexpr int kDataVersion = 4;

/// "shard-00003-of-00016.h5" for shard 3 of 16.
std::string ShardFileName(int index, int count);

/// Dataset-level facts stored as attributes of every shard.
struct ShardInfo {
  std::string family;       ///< scene config name
  std::string config_yaml;  ///< the full config text the shard was made from
  uint64_t base_seed = 0;
  int shard_index = 0, shard_count = 1;
  uint64_t first_episode = 0;   ///< dataset index of the shard's first episode
  uint64_t episodes_total = 0;  ///< episodes in the whole dataset
  std::string stowsim_version = kVersion;
  int data_version = kDataVersion;  ///< kDataVersion; read as 1 from a shard without it
};

/// The canonical content hash of an episode (XXH3-128 over every stored field
/// in a fixed byte order), as 32 lowercase hex digits.
std::string ContentHash(const Episode& episode);

/// Writes the shard atomically (temporary name, then rename). Sets nothing in
/// `episodes`; their content_hash must already be ContentHash(episode).
void WriteShard(const std::string& path, const ShardInfo& info,
                const std::vector<Episode>& episodes);

/// Writes one shard episode by episode, so a generator holds only the episodes
/// not yet written; the file is the one WriteShard writes for the same
/// episodes, byte for byte. It appears under `path` only at Commit(); a writer
/// destroyed before (an exception, a stopped run) removes its temporary file.
/// Append throws std::invalid_argument, leaving nothing under `path`, when an
/// episode's index does not increase or its content_hash is not
/// ContentHash(episode); Commit when fewer or more than `episode_count`
/// episodes were appended. Calls must not overlap; each takes the HDF5 lock.
class ShardWriter {
 public:
  ShardWriter(const std::string& path, const ShardInfo& info, uint64_t episode_count);
  ~ShardWriter();
  ShardWriter(const ShardWriter&) = delete;
  ShardWriter& operator=(const ShardWriter&) = delete;

  void Append(const Episode& episode);
  void Commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reads a whole shard. Throws InputError naming the file (and the dataset or
/// attribute) if it is not HDF5, is truncated, is not a stowsim shard, has an
/// unknown schema version, a data_version outside [1, kDataVersion], or an
/// episode fails its content hash.
std::vector<Episode> ReadShard(const std::string& path, ShardInfo* info = nullptr);

/// What `stowsim inspect` needs per episode, read without images or meshes.
struct EpisodeSummary {
  uint64_t index = 0, seed = 0;
  Strategy strategy = Strategy::kDirect;
  double gcu = 0, production_cost = 0;
  int items = 0, affordances = 0, modes = 0;
  int rejections = 0;  ///< scene attempts rejected before this episode's scene
  std::string content_hash;
};
std::vector<EpisodeSummary> ReadShardSummary(const std::string& path, ShardInfo* info = nullptr);

/// The complete shards (final names shard-NNNNN-of-MMMMM.h5 of regular files,
/// no temporaries) in `dir`, sorted by shard index, without reading them;
/// empty for a directory without one. What OpenDatasets lists: readers call
/// that instead. Throws InputError for a missing directory or a path that is
/// not a directory, as OpenDatasets.
std::vector<std::string> ListShards(const std::string& dir);

/// One shard's data version and the dataset directory it was found in (what
/// CheckDataVersions compares).
struct ShardVersion {
  std::string dir;    ///< the dataset directory, as given
  std::string shard;  ///< the shard's path
  int data_version = kDataVersion;
};

/// Refuses data of several data versions (ShardInfo::data_version): with
/// `allow_mixed` false, throws InputError naming two shards of one directory
/// that disagree, or else two directories that disagree, both versions and
/// the flag --allow-mixed-versions, e.g. "data/b: data_version = 1, differs
/// from data/a's data_version = 2 (pass --allow-mixed-versions to mix them)".
/// With `allow_mixed`, returns a note saying which versions are mixed and
/// where. Returns "" when every shard has the same version (or there is none).
std::string CheckDataVersions(const std::vector<ShardVersion>& shards, bool allow_mixed);

/// The one index of dataset directories (see the file comment): for each
/// directory, in the order given, its complete shards by shard index, each
/// with its attributes and the summaries of its episodes as stored. Read with
/// ReadShardSummary: no images, no meshes.
struct DatasetIndex {
  /// One complete shard.
  struct Shard {
    std::string dir;                       ///< the dataset directory it is in, as given
    std::string path;                      ///< the shard file (ListShards)
    ShardInfo info;                        ///< its attributes
    std::vector<EpisodeSummary> episodes;  ///< its episodes, as stored
  };
  /// One episode: where it is stored and its dataset index.
  struct Entry {
    size_t shard;      ///< into `shards`
    size_t position;   ///< within the shard, into Shard::episodes
    uint64_t episode;  ///< dataset index
  };
  std::vector<std::string> dirs;  ///< as given
  std::vector<Shard> shards;      ///< directories as given, then by shard index
  std::vector<Entry> entries;     ///< every episode, in the order of `shards`, then as stored

  /// Each shard's data version, in the order of `shards` (what CheckDataVersions takes).
  std::vector<ShardVersion> versions() const;
  /// The summary of an entry.
  const EpisodeSummary& summary(const Entry& e) const {
    return shards[e.shard].episodes[e.position];
  }
};

/// Indexes the dataset directories `dirs` (several to train on several
/// datasets together; one for every other use). Every directory is checked
/// and listed before any shard is read. Throws InputError with one line:
///   "<dir>: directory = (missing), must be a dataset directory"
///   "<dir>: directory = (not a directory), must be a dataset directory"
///   "<dir>: shards = (none), must hold at least one complete shard-*-of-*.h5"
/// (temporaries of an unfinished run and other files are not shards), and as
/// ReadShardSummary for a shard it cannot read. Data versions are not
/// compared: pass versions() to CheckDataVersions.
DatasetIndex OpenDatasets(const std::vector<std::string>& dirs);

}  // namespace stowsim::io

namespace stowsim::io {

/// What model training needs per episode, read without images or meshes: the
/// perception voxel channels occupy / object / blade (kVoxelCount bytes each,
/// 0 or 1, VoxelIndex order of core/voxel_grid.h), the episode index and its
/// stored content hash (not recomputed: that would need the whole episode).
struct EpisodeVoxels {
  uint64_t index = 0;
  std::string content_hash;
  std::vector<uint8_t> occupy, object, blade;
};

/// Reads the voxels of every episode of a shard, in index order. Throws
/// InputError naming the file and dataset like ReadShard, and for an episode
/// stored without perception ("generate" without perception voxels).
std::vector<EpisodeVoxels> ReadShardVoxels(const std::string& path, ShardInfo* info = nullptr);

}  // namespace stowsim::io

namespace stowsim::io {

/// What the flow-matching baselines read per episode (RGB FM, PC FM and the
/// voxel model), without scene JSON, meshes or affordances. Bin frame B.
struct EpisodeInputs {
  uint64_t index = 0;
  std::string content_hash;  ///< as stored (not recomputed, like EpisodeVoxels)
  Strategy strategy = Strategy::kDirect;
  BladePlacement critical;   ///< the executed critical pose (production label), in B
  cv::Mat rgb, depth, mask;  ///< as Episode (BGR); empty unless images were asked for
  /// fx, fy, cx, cy from K; width and height from the shape of `rgb` (read even
  /// without the images; 0 for an episode stored without images).
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();  ///< camera pose in B
  std::vector<uint8_t> occupy, object, blade;  ///< perception voxels; empty unless asked for
};

/// Which of the large parts ReadShardInputs reads.
struct InputParts {
  bool images = false;  ///< rgb, depth, mask
  bool voxels = false;  ///< perception/voxels (occupy, object, blade)
};

/// Reads the baseline inputs of every episode of a shard, in index order. The
/// values equal ReadShard's: `critical` is Episode::critical().placement,
/// `intrinsics` and `X_BC` are Episode::scene's. Throws InputError naming the
/// file and dataset like ReadShard, when K is not [[fx, 0, cx], [0, fy, cy],
/// [0, 0, 1]], when rgb is not H x W x 3 or not the size K was made for (its
/// principal point more than 20% of the image size from the image centre),
/// when critical_step does not index the trajectory, and, with
/// `parts.voxels`, for an episode stored without perception.
std::vector<EpisodeInputs> ReadShardInputs(const std::string& path, InputParts parts,
                                           ShardInfo* info = nullptr);

/// The same for the one episode of the shard whose dataset index is `episode`
/// (the others are neither read nor checked). Throws InputError as
/// ReadShardInputs, and when the shard has no such episode.
EpisodeInputs ReadEpisodeInputs(const std::string& path, InputParts parts, uint64_t episode);

}  // namespace stowsim::io
