// Checkpoints: round trip, the file is a torch archive with an XXH3 trailer,
// and refusing another architecture or format, a format-1 file, a truncated or
// damaged file.
#include "model/checkpoint.h"

#include <xxhash.h>

#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/errors.h"
#include "model/internal/checkpoint_archive.h"

namespace stowsim::model {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string TempPath(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "stowsim_checkpoint_test";
  fs::create_directories(dir);
  return (dir / name).string();
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string Hex(uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, v);
  return buf;
}

void Spit(const std::string& path, const std::string& data) {
  std::ofstream(path, std::ios::binary) << data;
}

std::string LoadError(const std::string& path) {
  VulcanVoxel net(0);
  try {
    LoadCheckpoint(path, net);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(CheckpointTest, RoundTripRestoresWeightsAndMeta) {
  const std::string path = TempPath("round.vvckpt");
  VulcanVoxel a(1);
  torch::optim::Adam adam(a->parameters(), torch::optim::AdamOptions(1e-3));
  CheckpointMeta meta;
  meta.epochs_done = 2;
  meta.seed = 99;
  meta.history = {{1, 0.5, 0.6, 0.1, 0.05, 12.5}, {2, 0.4, 0.5, 0.2, 0.11, 13.0}};
  SaveCheckpoint(path, a, &adam, meta);
  VulcanVoxel b(2);
  torch::optim::Adam adam_b(b->parameters(), torch::optim::AdamOptions(1e-3));
  const CheckpointMeta r = LoadCheckpoint(path, b, &adam_b);
  EXPECT_EQ(r.epochs_done, 2);
  EXPECT_EQ(r.seed, 99u);
  ASSERT_EQ(r.history.size(), 2u);
  EXPECT_DOUBLE_EQ(r.history[1].val_blade_iou, 0.11);
  const auto pa = a->parameters(), pb = b->parameters();
  for (size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::equal(pa[i], pb[i]));
}

TEST(CheckpointTest, FileIsATorchArchiveHoldingTheMetadata) {
  // torch's own reader opens the file as it is (the zip reader ignores the
  // trailer) and finds the metadata as IValues.
  const std::string path = TempPath("plain.vvckpt");
  VulcanVoxel net(1);
  CheckpointMeta meta;
  meta.epochs_done = 3;
  SaveCheckpoint(path, net, nullptr, meta);
  torch::serialize::InputArchive archive;
  archive.load_from(path);
  c10::IValue v;
  ASSERT_TRUE(archive.try_read("architecture", v));
  EXPECT_EQ(v.toStringRef(), VulcanVoxelImpl::Descriptor());
  ASSERT_TRUE(archive.try_read("format_version", v));
  EXPECT_EQ(v.toInt(), kCheckpointFormatVersion);
  ASSERT_TRUE(archive.try_read("epochs_done", v));
  EXPECT_EQ(v.toInt(), 3);
  const std::string data = Slurp(path);
  const std::string trailer = data.substr(data.size() - 25);
  EXPECT_EQ(trailer, "xxh3-64=" + Hex(XXH3_64bits(data.data(), data.size() - 25)) + "\n");
}

TEST(CheckpointTest, RefusesAnotherArchitecture) {
  const std::string path = TempPath("other.vvckpt");
  VulcanVoxel net(1);
  Spit(path, internal::Sealed(internal::CheckpointArchive(*net, nullptr, {}, "SomeOtherNet/v7",
                                                          kCheckpointFormatVersion)));
  EXPECT_EQ(LoadError(path), path +
                                 ": architecture = \"SomeOtherNet/v7\", another network "
                                 "architecture; this stowsim builds \"" +
                                 VulcanVoxelImpl::Descriptor() + "\"");
}

TEST(CheckpointTest, RefusesALaterFormatVersion) {
  const std::string path = TempPath("v3.vvckpt");
  VulcanVoxel net(1);
  Spit(path, internal::Sealed(
                 internal::CheckpointArchive(*net, nullptr, {}, VulcanVoxelImpl::Descriptor(), 3)));
  EXPECT_EQ(LoadError(path), path + ": format_version = 3, this stowsim reads checkpoint format 2");
}

TEST(CheckpointTest, RefusesTheFormat1CheckpointWithWhatToDo) {
  // The head of a format-1 file as stowsim 0.1.0 wrote it before format 2: a
  // text header, key=value meta, the torch archives, an FNV-1a trailer.
  const std::string path = TempPath("format1.vvckpt");
  Spit(path, "stowsim-vulcanvoxel-checkpoint\nformat_version=1\narchitecture=" +
                 VulcanVoxelImpl::Descriptor() +
                 "\nsizes=12 0 0\nepochs_done=1\nfnv1a64=0123456789abcdef\n");
  const std::string error = LoadError(path);
  EXPECT_EQ(error, path +
                       ": format_version = 1, this is the pre-2 checkpoint format (text header), "
                       "which this stowsim no longer reads; retrain with `stowsim train`, or use a "
                       "stowsim from before checkpoint format 2");
  EXPECT_EQ(error.find('\n'), std::string::npos);
}

TEST(CheckpointTest, RefusesATruncatedFile) {
  const std::string path = TempPath("full.vvckpt"), cut = TempPath("cut.vvckpt");
  VulcanVoxel net(1);
  SaveCheckpoint(path, net, nullptr, {});
  const std::string data = Slurp(path);
  Spit(cut, data.substr(0, data.size() / 2));
  EXPECT_EQ(LoadError(cut), cut + ": size = " + std::to_string(data.size() / 2) +
                                " bytes, the file does not end with the \"xxh3-64=<16 hex "
                                "digits>\" trailer: the checkpoint is truncated or damaged");
}

TEST(CheckpointTest, RefusesADamagedFile) {
  const std::string path = TempPath("ok.vvckpt"), bad = TempPath("flipped.vvckpt");
  VulcanVoxel net(1);
  SaveCheckpoint(path, net, nullptr, {});
  std::string data = Slurp(path);
  data[data.size() / 2] ^= 0x40;
  Spit(bad, data);
  const size_t archive_size = data.size() - 25;
  EXPECT_EQ(LoadError(bad), bad + ": xxh3-64 = " + data.substr(archive_size + 8, 16) +
                                ", does not match the contents (" +
                                Hex(XXH3_64bits(data.data(), archive_size)) +
                                "): the checkpoint is damaged");
}

TEST(CheckpointTest, RefusesAnotherFile) {
  const std::string path = TempPath("text.vvckpt");
  Spit(path, "hello\n");
  EXPECT_EQ(LoadError(path), path +
                                 ": header = \"hello\", not a stowsim checkpoint (must be a "
                                 "torch archive followed by an \"xxh3-64=\" trailer)");
}

}  // namespace
}  // namespace stowsim::model
