#pragma once
/// @file The checksum trailer that frames a file: its payload, then one line
/// "xxh3-64=<16 lower-case hex digits>\n" holding the XXH3-64 of every payload
/// byte. A checkpoint (model/checkpoint.h) is a torch archive framed this way,
/// so that a truncated or damaged file is refused before libtorch reads it.
///
/// Tested in tests/io/checksum_trailer_test.cc and, through the checkpoint
/// reader, tests/model/checkpoint_test.cc.

#include <cstddef>
#include <cstdint>
#include <string>

namespace stowsim::io {

/// "xxh3-64=": the tag that opens the trailer line.
inline constexpr char kChecksumTrailerTag[] = "xxh3-64=";
/// The trailer line's length: the tag, 16 hex digits and '\n' (25 bytes).
inline constexpr size_t kChecksumTrailerSize = sizeof kChecksumTrailerTag - 1 + 16 + 1;

/// The XXH3-64 of `size` bytes at `data`, as 16 lower-case hex digits.
std::string Xxh3Hex(const char* data, size_t size);

/// `payload` followed by its trailer line.
std::string WithChecksumTrailer(const std::string& payload);

/// The payload size of `data`, a whole framed file read from `path`, after
/// checking that it ends with a trailer line and that the checksum matches.
/// `what` names the kind of file in the refusal ("checkpoint"). Throws
/// InputError naming `path`: field "size" when the file does not end with a
/// trailer (truncated or not framed), field "xxh3-64" when the stored checksum
/// is not that of the payload (damaged).
size_t CheckedPayloadSize(const std::string& data, const std::string& path,
                          const std::string& what);

}  // namespace stowsim::io
