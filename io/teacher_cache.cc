#include "io/teacher_cache.h"

#include <stdexcept>

#include "core/errors.h"
#include "core/voxel_grid.h"
#include "io/internal/hdf5_file.h"

namespace stowsim::io {
namespace {

using internal::Hdf5Error;
using internal::Hdf5Session;
using internal::Node;

constexpr const char* kFormat = "stowsim-teacher-cache";
constexpr int32_t kVersion = 1;

}  // namespace

void WriteTeacherCache(const std::string& path, const TeacherCache& cache) {
  const size_t n = cache.episodes.size();
  if (cache.content_hashes.size() != n ||
      cache.occupancy.size() != n * static_cast<size_t>(kVoxelCount)) {
    throw std::invalid_argument("WriteTeacherCache: sizes disagree");
  }
  internal::WriteFileAtomically(path, [&](Node& root) {
    root.SetAttribute("format", kFormat);
    root.SetAttribute("version", kVersion);
    root.SetAttribute("teacher", cache.teacher);
    root.WriteArray("episode", {static_cast<hsize_t>(n)}, cache.episodes.data());
    root.WriteStrings("content_hash", cache.content_hashes);
    internal::Storage storage;
    storage.compress = true;
    root.WriteArray("occupancy", {static_cast<hsize_t>(n), static_cast<hsize_t>(kVoxelCount)},
                    cache.occupancy.data(), storage);
  });
}

TeacherCache ReadTeacherCache(const std::string& path) {
  Hdf5Session session;
  try {
    const Node root = Node::OpenFile(path);
    const std::string format =
        root.HasAttribute("format") ? root.StringAttribute("format") : std::string();
    if (format != kFormat) {
      ThrowInputError(path, "format", format.empty() ? "(missing)" : "\"" + format + "\"",
                      "must be \"" + std::string(kFormat) + "\"");
    }
    TeacherCache c;
    c.teacher = root.StringAttribute("teacher");
    c.episodes = root.ReadArray<uint64_t>("episode");
    c.content_hashes = root.ReadStrings("content_hash");
    std::vector<hsize_t> dims;
    c.occupancy = root.ReadArray<uint8_t>("occupancy", &dims);
    const size_t n = c.episodes.size();
    if (c.content_hashes.size() != n || dims.size() != 2 || dims[0] != n ||
        dims[1] != static_cast<hsize_t>(kVoxelCount)) {
      ThrowInputError(path, "occupancy", "(shape)",
                      "must be [episodes, 32768] with one content_hash per episode");
    }
    return c;
  } catch (const Hdf5Error& e) {
    ThrowInputError(path, e.object(), e.what(),
                    e.object() == "file" ? "must be a complete stowsim teacher cache (HDF5)"
                                         : "must be present and readable in a teacher cache");
  }
}

}  // namespace stowsim::io
