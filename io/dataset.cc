#include "io/dataset.h"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <stdexcept>
#include <tuple>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/voxel_grid.h"
#include "io/internal/camera_matrix.h"
#include "io/internal/field_table.h"
#include "io/internal/hdf5_file.h"
#include "io/internal/shard_schema.h"
#include "io/internal/stored_episode.h"

namespace stowsim::io {
namespace {

using internal::Hdf5Error;
using internal::Hdf5Session;
using internal::Node;
using internal::ReadStored;
using internal::StoredEpisode;

constexpr char kFormat[] = "stowsim-shard";
/// Episode groups are named by 8 decimal digits so that name order is index order.
constexpr uint64_t kMaxEpisodeIndex = 99999999;
constexpr int kMaxShardCount = 99999;

std::string EpisodeName(uint64_t index) {
  char name[32];
  std::snprintf(name, sizeof(name), "%08" PRIu64, index);
  return name;
}

/// One ShardInfo member stored as a root attribute.
struct InfoAttribute {
  std::function<void(const ShardInfo&, const Node&)> write;
  std::function<void(ShardInfo*, const Node&)> read;
};

template <typename FileT, typename M>
InfoAttribute NumberAttribute(const char* name, M ShardInfo::*member) {
  return {[=](const ShardInfo& info, const Node& root) {
            root.SetAttribute(name, static_cast<FileT>(info.*member));
          },
          [=](ShardInfo* info, const Node& root) {
            info->*member = static_cast<M>(root.Attribute<FileT>(name));
          }};
}

InfoAttribute TextAttribute(const char* name, std::string ShardInfo::*member) {
  return {[=](const ShardInfo& info, const Node& root) { root.SetAttribute(name, info.*member); },
          [=](ShardInfo* info, const Node& root) { info->*member = root.StringAttribute(name); }};
}

/// The ShardInfo attributes, in file order (after stowsim_schema_version and
/// format, before data_version and episode_count).
const std::vector<InfoAttribute>& InfoAttributes() {
  static const std::vector<InfoAttribute> attributes = {
      TextAttribute("family", &ShardInfo::family),
      TextAttribute("config_yaml", &ShardInfo::config_yaml),
      NumberAttribute<uint64_t>("base_seed", &ShardInfo::base_seed),
      NumberAttribute<int32_t>("shard_index", &ShardInfo::shard_index),
      NumberAttribute<int32_t>("shard_count", &ShardInfo::shard_count),
      NumberAttribute<uint64_t>("first_episode", &ShardInfo::first_episode),
      NumberAttribute<uint64_t>("episodes_total", &ShardInfo::episodes_total),
      TextAttribute("stowsim_version", &ShardInfo::stowsim_version),
  };
  return attributes;
}

/// Runs `body` and turns adapter failures into the standard InputError.
template <typename F>
auto Guarded(const std::string& file, F&& body) {
  try {
    return body();
  } catch (const Hdf5Error& e) {
    ThrowInputError(file, e.object(), e.what(),
                    e.object() == "file"
                        ? "must be a complete stowsim HDF5 shard"
                        : "must be present and readable in a complete stowsim shard");
  }
}

/// Opens a shard and checks its identity and version; fills `info` if given.
/// Returns the file and the names of its episode groups, in index order.
Node OpenShard(const std::string& file, ShardInfo* info, std::vector<std::string>* groups) {
  Node root = Node::OpenFile(file);
  if (!root.HasAttribute("format")) {
    ThrowInputError(
        file, "format", "(missing)",
        "not a stowsim shard: the root attribute must be \"" + std::string(kFormat) + "\"");
  }
  const std::string format = root.StringAttribute("format");
  if (format != kFormat) {
    ThrowInputError(file, "format", "\"" + format + "\"",
                    "not a stowsim shard: must be \"" + std::string(kFormat) + "\"");
  }
  if (!root.HasAttribute("stowsim_schema_version")) {
    ThrowInputError(file, "stowsim_schema_version", "(missing)",
                    "this stowsim reads version " + std::to_string(kDatasetSchemaVersion));
  }
  const int64_t version = root.Attribute<int64_t>("stowsim_schema_version");
  if (version != kDatasetSchemaVersion) {
    ThrowInputError(file, "stowsim_schema_version", std::to_string(version),
                    "this stowsim reads version " + std::to_string(kDatasetSchemaVersion));
  }
  ShardInfo read;
  for (const InfoAttribute& a : InfoAttributes()) a.read(&read, root);
  // Shards written before data_version existed hold data version 1.
  const int64_t data_version =
      root.HasAttribute("data_version") ? root.Attribute<int64_t>("data_version") : 1;
  if (data_version < 1 || data_version > kDataVersion) {
    ThrowInputError(file, "data_version", std::to_string(data_version),
                    "this stowsim reads data versions 1 to " + std::to_string(kDataVersion));
  }
  read.data_version = static_cast<int>(data_version);
  const uint64_t count = root.Attribute<uint64_t>("episode_count");

  const Node episodes = root.OpenGroup("episodes");
  *groups = episodes.Children();
  static const std::regex kEpisodeName("[0-9]{8}");
  for (const std::string& name : *groups) {
    if (!std::regex_match(name, kEpisodeName)) {
      ThrowInputError(file, episodes.Child(name), "(unexpected object)",
                      "episode groups are named by their 8-digit index");
    }
  }
  if (groups->size() != count) {
    ThrowInputError(file, "episode_count", std::to_string(count),
                    "but the file holds " + std::to_string(groups->size()) + " episodes");
  }
  if (info) *info = read;
  return root;
}

}  // namespace

std::string ShardFileName(int index, int count) {
  if (count < 1 || count > kMaxShardCount || index < 0 || index >= count) {
    throw std::invalid_argument("ShardFileName: need 0 <= index < count <= 99999, got index " +
                                std::to_string(index) + " of " + std::to_string(count));
  }
  char name[64];
  std::snprintf(name, sizeof(name), "shard-%05d-of-%05d.h5", index, count);
  return name;
}

std::string ContentHash(const Episode& episode) {
  return internal::HashStored(internal::Store(episode));
}

struct ShardWriter::Impl {
  std::string path;
  AtomicFile file;
  uint64_t episode_count = 0, appended = 0;
  uint64_t last_index = 0;  ///< of the last episode appended, when appended > 0
  std::unique_ptr<Node> root, group;

  Impl(const std::string& p, uint64_t count) : path(p), file(p), episode_count(count) {}
  ~Impl() {
    if (!root) return;
    Hdf5Session session;  // HDF5 closes under its lock
    group.reset();
    root.reset();
  }
  template <typename F>
  void Guard(F&& f) {
    Hdf5Session session;
    try {
      f();
    } catch (const Hdf5Error& e) {
      throw std::runtime_error("cannot write " + path + ": " + e.object() + " " + e.what());
    }
  }
};

ShardWriter::ShardWriter(const std::string& path, const ShardInfo& info, uint64_t episode_count)
    : impl_(std::make_unique<Impl>(path, episode_count)) {
  if (info.shard_count < 1 || info.shard_index < 0 || info.shard_index >= info.shard_count) {
    throw std::invalid_argument("WriteShard " + path + ": shard_index " +
                                std::to_string(info.shard_index) + " of " +
                                std::to_string(info.shard_count) + " is out of range");
  }
  if (info.data_version < 1 || info.data_version > kDataVersion) {
    throw std::invalid_argument("WriteShard " + path + ": data_version " +
                                std::to_string(info.data_version) + " is not in [1, " +
                                std::to_string(kDataVersion) + "]");
  }
  impl_->Guard([&] {
    impl_->root = std::make_unique<Node>(Node::CreateFile(impl_->file.tmp_path()));
    const Node& root = *impl_->root;
    root.SetAttribute("stowsim_schema_version", static_cast<int32_t>(kDatasetSchemaVersion));
    root.SetAttribute("format", kFormat);
    for (const InfoAttribute& a : InfoAttributes()) a.write(info, root);
    root.SetAttribute("data_version", static_cast<int32_t>(info.data_version));
    root.SetAttribute("episode_count", episode_count);
    impl_->group = std::make_unique<Node>(root.CreateGroup("episodes"));
  });
}

ShardWriter::~ShardWriter() = default;

void ShardWriter::Append(const Episode& e) {
  Impl& w = *impl_;
  if (e.index > kMaxEpisodeIndex || (w.appended > 0 && e.index <= w.last_index)) {
    throw std::invalid_argument("WriteShard " + w.path + ": episode indices must increase and be " +
                                "<= 99999999; episode " + std::to_string(w.appended) +
                                " has index " + std::to_string(e.index));
  }
  const StoredEpisode stored = internal::Store(e);
  const std::string hash = internal::HashStored(stored);
  if (e.content_hash != hash) {
    throw std::invalid_argument("WriteShard " + w.path + ": episode " + std::to_string(e.index) +
                                " has content_hash \"" + e.content_hash +
                                "\", must be ContentHash(episode) = " + hash);
  }
  w.Guard([&] {
    const Node g = w.group->CreateGroup(EpisodeName(stored.index));
    internal::WriteStored(g, stored);
    g.SetAttribute("content_hash", e.content_hash);
  });
  w.last_index = e.index;
  ++w.appended;
}

void ShardWriter::Commit() {
  Impl& w = *impl_;
  if (w.appended != w.episode_count) {
    throw std::invalid_argument("WriteShard " + w.path + ": " + std::to_string(w.appended) +
                                " episodes appended, the shard declares " +
                                std::to_string(w.episode_count));
  }
  w.Guard([&] {
    w.group.reset();
    w.root->CloseFile();
    w.root.reset();
  });
  w.file.Commit();
}

void WriteShard(const std::string& path, const ShardInfo& info,
                const std::vector<Episode>& episodes) {
  ShardWriter writer(path, info, episodes.size());
  for (const Episode& e : episodes) writer.Append(e);
  writer.Commit();
}

std::vector<Episode> ReadShard(const std::string& path, ShardInfo* info) {
  Hdf5Session session;
  return Guarded(path, [&] {
    std::vector<std::string> groups;
    const Node root = OpenShard(path, info, &groups);
    const Node episodes = root.OpenGroup("episodes");
    std::vector<Episode> out;
    out.reserve(groups.size());
    for (const std::string& name : groups) {
      const Node g = episodes.OpenGroup(name);
      StoredEpisode s = ReadStored(path, g);
      if (EpisodeName(s.index) != name) {
        ThrowInputError(path, g.Child("index"), std::to_string(s.index),
                        "must equal the group name " + name);
      }
      const std::string stored_hash = g.StringAttribute("content_hash");
      const std::string hash = internal::HashStored(s);
      if (hash != stored_hash) {
        ThrowInputError(path, g.Child("content_hash"), stored_hash,
                        "does not match the episode's content (recomputed " + hash +
                            "): the episode was modified or damaged");
      }
      out.push_back(internal::Rebuild(path, g.path(), std::move(s), stored_hash));
    }
    return out;
  });
}

std::vector<EpisodeSummary> ReadShardSummary(const std::string& path, ShardInfo* info) {
  Hdf5Session session;
  return Guarded(path, [&] {
    std::vector<std::string> groups;
    const Node root = OpenShard(path, info, &groups);
    const Node episodes = root.OpenGroup("episodes");
    const internal::CompoundType type = internal::AffordanceCompoundType();
    const internal::Hid mode_only = type.MemberOnly("mode");
    std::vector<EpisodeSummary> out;
    for (const std::string& name : groups) {
      const Node g = episodes.OpenGroup(name);
      // The small datasets only: no images, no scene JSON.
      const StoredEpisode stored = ReadStored(
          path, g, {"index", "seed", "strategy", "gcu", "production_cost", "rejections"});
      EpisodeSummary s;
      s.index = stored.index;
      s.seed = stored.seed;
      s.strategy = static_cast<Strategy>(stored.strategy);
      s.gcu = stored.gcu;
      s.production_cost = stored.production_cost;
      const Node items = g.OpenGroup("items");
      internal::ReadContext context;
      context.file = path;
      internal::CheckShape(&context, items, "pose", items.Dims("pose"), {"N", 7}, "must be N x 7");
      s.items = static_cast<int>(context.extents.at("N"));
      size_t rows = 0;
      const std::vector<unsigned char> modes =
          g.ReadCompound("affordances", mode_only.get(), sizeof(int32_t), &rows);
      std::set<int32_t> labels;
      for (size_t i = 0; i < rows; ++i) {
        int32_t mode;
        std::memcpy(&mode, modes.data() + i * sizeof(int32_t), sizeof(mode));
        if (mode >= 0) labels.insert(mode);
      }
      s.affordances = static_cast<int>(rows);
      s.modes = static_cast<int>(labels.size());
      s.rejections = stored.rejections;
      s.content_hash = g.StringAttribute("content_hash");
      out.push_back(std::move(s));
    }
    return out;
  });
}

std::vector<std::string> ListShards(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (!fs::is_directory(dir, error)) {
    ThrowInputError(dir, "directory", fs::exists(dir, error) ? "(not a directory)" : "(missing)",
                    "must be a dataset directory");
  }
  static const std::regex kShardName("shard-([0-9]{5})-of-([0-9]{5})\\.h5");
  std::vector<std::tuple<int, int, std::string>> found;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    std::smatch match;
    if (!std::regex_match(name, match, kShardName) || !entry.is_regular_file(error)) continue;
    found.emplace_back(std::stoi(match[1]), std::stoi(match[2]), entry.path().string());
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> paths;
  for (const auto& [index, count, file] : found) paths.push_back(file);
  return paths;
}

DatasetIndex OpenDatasets(const std::vector<std::string>& dirs) {
  DatasetIndex index;
  index.dirs = dirs;
  for (const std::string& dir : dirs) {
    const std::vector<std::string> shards = ListShards(dir);
    if (shards.empty()) {
      ThrowInputError(dir, "shards", "(none)", "must hold at least one complete shard-*-of-*.h5");
    }
    for (const std::string& shard : shards) index.shards.push_back({dir, shard, {}, {}});
  }
  for (size_t s = 0; s < index.shards.size(); ++s) {
    DatasetIndex::Shard& shard = index.shards[s];
    shard.episodes = ReadShardSummary(shard.path, &shard.info);
    for (size_t j = 0; j < shard.episodes.size(); ++j) {
      index.entries.push_back({s, j, shard.episodes[j].index});
    }
  }
  return index;
}

std::vector<ShardVersion> DatasetIndex::versions() const {
  std::vector<ShardVersion> out;
  for (const Shard& s : shards) out.push_back({s.dir, s.path, s.info.data_version});
  return out;
}

std::string CheckDataVersions(const std::vector<ShardVersion>& shards, bool allow_mixed) {
  // The directories in order of first appearance, each with its shards.
  std::vector<std::string> dirs;
  std::map<std::string, std::vector<const ShardVersion*>> of_dir;
  std::set<int> versions;
  for (const ShardVersion& s : shards) {
    if (of_dir.find(s.dir) == of_dir.end()) dirs.push_back(s.dir);
    of_dir[s.dir].push_back(&s);
    versions.insert(s.data_version);
  }
  if (versions.size() <= 1) return "";
  const auto refuse = [](const std::string& name, int version, const std::string& other_name,
                         int other) {
    ThrowInputError(name, "data_version", std::to_string(version),
                    "differs from " + other_name + "'s data_version = " + std::to_string(other) +
                        " (pass --allow-mixed-versions to mix them)");
  };
  if (!allow_mixed) {
    const ShardVersion& first = *of_dir.at(dirs.front()).front();
    for (const std::string& dir : dirs) {
      const std::vector<const ShardVersion*>& in = of_dir.at(dir);
      for (const ShardVersion* s : in) {
        if (s->data_version != in.front()->data_version) {
          refuse(s->shard, s->data_version, in.front()->shard, in.front()->data_version);
        }
      }
      if (in.front()->data_version != first.data_version) {
        refuse(dir, in.front()->data_version, first.dir, first.data_version);
      }
    }
  }
  // "data versions 1 and 2 mixed (--allow-mixed-versions): data/a data_version 2;
  // data/b data_version 1 (1 shard), 2 (3 shards)".
  std::string note = "data versions ";
  size_t i = 0;
  for (int v : versions) {
    note += (i == 0 ? "" : i + 1 == versions.size() ? " and " : ", ") + std::to_string(v);
    ++i;
  }
  note += " mixed (--allow-mixed-versions):";
  for (size_t d = 0; d < dirs.size(); ++d) {
    std::map<int, int> count;
    for (const ShardVersion* s : of_dir.at(dirs[d])) ++count[s->data_version];
    note += std::string(d == 0 ? " " : "; ") + dirs[d] + " data_version ";
    size_t j = 0;
    for (const auto& [version, shards_of] : count) {
      note += (j++ == 0 ? "" : ", ") + std::to_string(version);
      if (count.size() > 1) {
        note += " (" + std::to_string(shards_of) + (shards_of == 1 ? " shard)" : " shards)");
      }
    }
  }
  return note;
}

std::vector<EpisodeVoxels> ReadShardVoxels(const std::string& path, ShardInfo* info) {
  Hdf5Session session;
  return Guarded(path, [&] {
    std::vector<std::string> groups;
    const Node root = OpenShard(path, info, &groups);
    const Node episodes = root.OpenGroup("episodes");
    std::vector<EpisodeVoxels> out;
    out.reserve(groups.size());
    for (const std::string& name : groups) {
      const Node g = episodes.OpenGroup(name);
      StoredEpisode stored = ReadStored(path, g, {"index", "perception/voxels"});
      if (!stored.perception) {
        ThrowInputError(path, g.Child("perception"), "(missing)",
                        "training needs the perception voxels of every episode");
      }
      EpisodeVoxels v;
      v.index = stored.index;
      v.content_hash = g.StringAttribute("content_hash");
      v.occupy = std::move(stored.perception->occupy);
      v.object = std::move(stored.perception->object);
      v.blade = std::move(stored.perception->blade);
      out.push_back(std::move(v));
    }
    return out;
  });
}

namespace {

/// fx, fy, cx, cy from the stored K (row-major; Store writes intrinsics.K(), so
/// the entries are the scene's own numbers) and the image size.
CameraIntrinsics IntrinsicsFromK(const std::string& file, const Node& g,
                                 const std::array<double, 9>& K, int width, int height) {
  if (K[1] != 0 || K[3] != 0 || K[6] != 0 || K[7] != 0 || K[8] != 1) {
    std::string value = "[";
    for (size_t i = 0; i < K.size(); ++i) value += (i ? ", " : "") + std::to_string(K[i]);
    ThrowInputError(file, g.Child("K"), value + "]",
                    "must be [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]");
  }
  return internal::IntrinsicsOfImage(K.data(), width, height, file, g.Child("rgb"));
}

}  // namespace

namespace {

/// ReadShardInputs of the episodes named in `only` (all of them when it is null).
std::vector<EpisodeInputs> ReadInputs(const std::string& path, InputParts parts, ShardInfo* info,
                                      const std::string* only_group) {
  Hdf5Session session;
  return Guarded(path, [&] {
    std::vector<std::string> groups;
    const Node root = OpenShard(path, info, &groups);
    const Node episodes = root.OpenGroup("episodes");
    std::vector<std::string> only = {
        "index",        "K", "X_BC", "strategy", "trajectory/pose", "trajectory/extension",
        "critical_step"};
    if (parts.images) only.insert(only.end(), {"rgb", "depth", "mask"});
    if (parts.voxels) only.push_back("perception/voxels");
    std::vector<EpisodeInputs> out;
    out.reserve(groups.size());
    for (const std::string& name : groups) {
      if (only_group != nullptr && name != *only_group) continue;
      const Node g = episodes.OpenGroup(name);
      StoredEpisode stored = ReadStored(path, g, only);
      if (EpisodeName(stored.index) != name) {
        ThrowInputError(path, g.Child("index"), std::to_string(stored.index),
                        "must equal the group name " + name);
      }
      const size_t steps = stored.trajectory_extension.size();
      if (stored.critical_step < 0 || static_cast<size_t>(stored.critical_step) >= steps) {
        ThrowInputError(path, g.Child("critical_step"), std::to_string(stored.critical_step),
                        "must index trajectory (" + std::to_string(steps) + " steps)");
      }
      if (parts.voxels && !stored.perception) {
        ThrowInputError(path, g.Child("perception"), "(missing)",
                        "training needs the perception voxels of every episode");
      }
      // The image size without reading the images: the shape of rgb.
      internal::ReadContext context;
      context.file = path;
      const std::vector<hsize_t> dims = g.Dims("rgb");
      internal::CheckShape(&context, g, "rgb", dims, {"H", "W", 3}, "must be H x W x 3");

      EpisodeInputs e;
      e.index = stored.index;
      e.content_hash = g.StringAttribute("content_hash");
      e.strategy = static_cast<Strategy>(stored.strategy);
      e.critical = internal::StoredPlacement(stored, static_cast<size_t>(stored.critical_step));
      e.rgb = std::move(stored.rgb);
      e.depth = std::move(stored.depth);
      e.mask = std::move(stored.mask);
      e.intrinsics =
          IntrinsicsFromK(path, g, stored.K, static_cast<int>(dims[1]), static_cast<int>(dims[0]));
      e.X_BC = PoseFromArray(stored.X_BC);
      if (stored.perception) {
        e.occupy = std::move(stored.perception->occupy);
        e.object = std::move(stored.perception->object);
        e.blade = std::move(stored.perception->blade);
      }
      out.push_back(std::move(e));
    }
    return out;
  });
}

}  // namespace

std::vector<EpisodeInputs> ReadShardInputs(const std::string& path, InputParts parts,
                                           ShardInfo* info) {
  return ReadInputs(path, parts, info, nullptr);
}

EpisodeInputs ReadEpisodeInputs(const std::string& path, InputParts parts, uint64_t episode) {
  const std::string group = EpisodeName(episode);
  std::vector<EpisodeInputs> read = ReadInputs(path, parts, nullptr, &group);
  if (read.size() != 1) {
    ThrowInputError(path, "episodes/" + group, "(missing)",
                    "the shard has no episode " + std::to_string(episode));
  }
  return std::move(read.front());
}

}  // namespace stowsim::io
