// The checksum trailer (io/framing/): a framed file is its payload and one
// line holding the payload's XXH3-64; reading gives the payload back and
// refuses a file that is cut short or has any byte changed.
#include "io/framing/checksum_trailer.h"

#include <xxhash.h>

#include <cinttypes>
#include <cstdio>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/errors.h"
#include "core/rng.h"

namespace stowsim::io {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

std::string LibraryHex(const std::string& bytes) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016" PRIx64,
                static_cast<uint64_t>(XXH3_64bits(bytes.data(), bytes.size())));
  return buf;
}

std::string RandomBytes(uint64_t seed, size_t size) {
  Rng rng(seed);
  std::string out(size, '\0');
  for (char& c : out) c = static_cast<char>(rng.UniformInt(0, 255));
  return out;
}

std::string Refusal(const std::string& data) {
  try {
    CheckedPayloadSize(data, "m.vvckpt", "checkpoint");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ChecksumTrailerTest, TheTrailerIsOneLineWithTheLibrarysXxh3OfThePayload) {
  // The digest of nothing is XXH3's published value for empty input.
  EXPECT_EQ(WithChecksumTrailer(""), "xxh3-64=2d06800538d394c2\n");
  for (const size_t size : {1u, 24u, 25u, 1000u}) {
    const std::string payload = RandomBytes(size, size);
    const std::string framed = WithChecksumTrailer(payload);
    ASSERT_EQ(framed.size(), payload.size() + kChecksumTrailerSize);
    EXPECT_EQ(framed.substr(0, payload.size()), payload);
    EXPECT_EQ(framed.substr(payload.size()), "xxh3-64=" + LibraryHex(payload) + "\n");
    EXPECT_EQ(CheckedPayloadSize(framed, "m.vvckpt", "checkpoint"), payload.size());
  }
}

TEST(ChecksumTrailerTest, RefusesAFileCutShortAtAnyLength) {
  const std::string framed = WithChecksumTrailer(RandomBytes(7, 300));
  for (size_t cut = 0; cut < framed.size(); ++cut) {
    const std::string error = Refusal(framed.substr(0, cut));
    EXPECT_THAT(error, StartsWith("m.vvckpt: ")) << "cut at " << cut;
    EXPECT_THAT(error, HasSubstr("the checkpoint is")) << "cut at " << cut;
  }
  EXPECT_EQ(Refusal(framed.substr(0, 100)),
            "m.vvckpt: size = 100 bytes, the file does not end with the \"xxh3-64=<16 hex "
            "digits>\" trailer: the checkpoint is truncated or damaged");
}

TEST(ChecksumTrailerTest, RefusesAnyChangedByteOfThePayloadOrTheDigest) {
  const std::string payload = RandomBytes(11, 200);
  const std::string framed = WithChecksumTrailer(payload);
  for (size_t at = 0; at < framed.size() - 1; ++at) {
    if (at >= payload.size() && at < payload.size() + 8) continue;  // the tag: "size" below
    std::string damaged = framed;
    damaged[at] = static_cast<char>(damaged[at] ^ 0x01);
    const std::string error = Refusal(damaged);
    EXPECT_THAT(error, StartsWith("m.vvckpt: xxh3-64 = ")) << "byte " << at;
    EXPECT_THAT(error, HasSubstr("the checkpoint is damaged")) << "byte " << at;
  }
  std::string bad_tag = framed;
  bad_tag[payload.size()] = 'X';
  EXPECT_THAT(Refusal(bad_tag), StartsWith("m.vvckpt: size = "));
  std::string flipped = framed;
  flipped[3] = static_cast<char>(flipped[3] ^ 0x40);
  EXPECT_EQ(Refusal(flipped),
            "m.vvckpt: xxh3-64 = " + LibraryHex(payload) + ", does not match the contents (" +
                LibraryHex(flipped.substr(0, payload.size())) + "): the checkpoint is damaged");
}

}  // namespace
}  // namespace stowsim::io
