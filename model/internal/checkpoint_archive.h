#pragma once
/// @file The two halves of a format-2 checkpoint (model/checkpoint.h), apart so
/// that tests can write files SaveCheckpoint never writes (another
/// architecture, another format version).

#include <cstdint>
#include <string>

#include "model/checkpoint.h"

namespace stowsim::model::internal {

/// The bytes of the torch archive of a checkpoint, with `architecture` and
/// `format_version` stored in place of the real ones.
std::string CheckpointArchive(torch::nn::Module& net, const torch::optim::Adam* optimizer,
                              const CheckpointMeta& meta, const std::string& architecture,
                              int64_t format_version);

/// `archive` followed by its trailer line "xxh3-64=<16 hex digits>\n".
std::string Sealed(const std::string& archive);

}  // namespace stowsim::model::internal
