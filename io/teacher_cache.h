#pragma once
/// @file The teacher cache of `stowsim distill` (docs/distill.md): a teacher's
/// Ô_blade for every training episode, computed once and kept beside the
/// student's run (<out>/teacher.h5) so that resumed and repeated runs reuse it.
///
/// HDF5 layout: root attributes format = "stowsim-teacher-cache", version 1,
/// teacher (the teacher's fingerprint: its checkpoint's architecture and
/// checksum); datasets episode (uint64 [N]), content_hash (strings [N]) and
/// occupancy (uint8 [N, 32768], probability × 255 rounded, VoxelIndex order,
/// gzip). Written atomically.

#include <cstdint>
#include <string>
#include <vector>

namespace stowsim::io {

struct TeacherCache {
  std::string teacher;  ///< fingerprint of the teacher that made it
  std::vector<uint64_t> episodes;
  std::vector<std::string> content_hashes;  ///< one per episode
  std::vector<uint8_t> occupancy;           ///< episodes.size() × kVoxelCount
};

/// Throws std::invalid_argument when the sizes disagree.
void WriteTeacherCache(const std::string& path, const TeacherCache& cache);

/// Throws InputError naming the file and field for a file that is not a
/// complete teacher cache or whose sizes disagree.
TeacherCache ReadTeacherCache(const std::string& path);

}  // namespace stowsim::io
