#include "io/framing/checksum_trailer.h"

#include <xxhash.h>

#include <cinttypes>
#include <cstdio>

#include "core/errors.h"

namespace stowsim::io {
namespace {

constexpr size_t kTagSize = sizeof kChecksumTrailerTag - 1;

}  // namespace

std::string Xxh3Hex(const char* data, size_t size) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, static_cast<uint64_t>(XXH3_64bits(data, size)));
  return buf;
}

std::string WithChecksumTrailer(const std::string& payload) {
  return payload + kChecksumTrailerTag + Xxh3Hex(payload.data(), payload.size()) + "\n";
}

size_t CheckedPayloadSize(const std::string& data, const std::string& path,
                          const std::string& what) {
  const size_t size = data.size();
  if (size < kChecksumTrailerSize ||
      data.compare(size - kChecksumTrailerSize, kTagSize, kChecksumTrailerTag) != 0 ||
      data.back() != '\n') {
    ThrowInputError(path, "size", std::to_string(size) + " bytes",
                    "the file does not end with the \"xxh3-64=<16 hex digits>\" trailer: the " +
                        what + " is truncated or damaged");
  }
  const size_t payload_size = size - kChecksumTrailerSize;
  const std::string stored = data.substr(payload_size + kTagSize, 16);
  const std::string computed = Xxh3Hex(data.data(), payload_size);
  if (stored != computed) {
    ThrowInputError(path, "xxh3-64", stored,
                    "does not match the contents (" + computed + "): the " + what + " is damaged");
  }
  return payload_size;
}

}  // namespace stowsim::io
