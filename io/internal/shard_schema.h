#pragma once
/// @file The schema of one episode group of a shard (docs/dataset.md), as
/// field tables (field_table.h): one row per dataset, from which the group is
/// written, read and content-hashed.
///
/// To add a field: add a member to StoredEpisode (or StoredPerception, or
/// validator::ReplayResult), fill it in Store / use it in Rebuild
/// (stored_episode.cc), and add one row to its table in shard_schema.cc. A row
/// added anywhere changes the content-hash stream: bump kHashDomain with it.

#include <string>
#include <vector>

#include "io/internal/hdf5_file.h"
#include "io/internal/stored_episode.h"

namespace stowsim::io::internal {

/// Image compression: gzip level 1, one chunk per image (docs/dataset.md). No
/// shuffle filter: on rendered depth (many zero pixels) it compresses worse.
/// Level 1 rather than 4: the write runs beside generation on the same cores,
/// and 60 default episodes took 3 % less time for 4 % larger shards.
constexpr Storage kImageStorage{true, 1, false};
/// Tables (affordances, meshes): gzip level 1 with the shuffle filter (the affordance
/// doubles sit on a 1 cm / 10 degree grid, so byte planes compress well).
constexpr Storage kTableStorage{true, 1, true};

/// Writes every dataset of `s` into the (new, empty) episode group `group`, in
/// the schema's order. The caller sets the `content_hash` attribute.
void WriteStored(const Node& group, const StoredEpisode& s);

/// Reads the episode group `group` of `file` (images back in BGR order),
/// checking every shape. `only` (paths relative to the group, e.g.
/// "perception/voxels") restricts the read to those datasets and groups; an
/// optional group that is absent stays empty. Throws InputError naming the
/// file and dataset, or Hdf5Error for a missing or unreadable one.
StoredEpisode ReadStored(const std::string& file, const Node& group,
                         const std::vector<std::string>& only = {});

/// The content hash of docs/dataset.md ("Content hash"), 32 hex digits.
std::string HashStored(const StoredEpisode& s);

/// The compound type of the `affordances` table (for reading single columns).
CompoundType AffordanceCompoundType();

}  // namespace stowsim::io::internal
