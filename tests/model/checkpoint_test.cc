// Checkpoints: round trip, and refusing another architecture or a truncated file.
#include "model/checkpoint.h"

#include <filesystem>
#include <fstream>
#include <iterator>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/errors.h"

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

TEST(CheckpointTest, RefusesAnotherArchitecture) {
  const std::string path = TempPath("arch.vvckpt"), other = TempPath("other.vvckpt");
  VulcanVoxel net(1);
  SaveCheckpoint(path, net, nullptr, {});
  std::string data = Slurp(path);
  const std::string ours = "architecture=" + VulcanVoxelImpl::Descriptor();
  data.replace(data.find(ours), ours.size(), "architecture=SomeOtherNet/v7");
  Spit(other, data);
  EXPECT_EQ(LoadError(other), other + ": architecture = \"SomeOtherNet/v7\", another network "
                                      "architecture; this stowsim builds \"" +
                                      VulcanVoxelImpl::Descriptor() + "\"");
}

TEST(CheckpointTest, RefusesATruncatedFile) {
  const std::string path = TempPath("full.vvckpt"), cut = TempPath("cut.vvckpt");
  VulcanVoxel net(1);
  SaveCheckpoint(path, net, nullptr, {});
  const std::string data = Slurp(path);
  Spit(cut, data.substr(0, data.size() / 2));
  const std::string error = LoadError(cut);
  EXPECT_THAT(error, HasSubstr(cut + ": size = " + std::to_string(data.size() / 2) + " bytes, the header declares " +
                                   std::to_string(data.size()) + " bytes: the checkpoint is truncated or damaged"));
}

TEST(CheckpointTest, RefusesADamagedFile) {
  const std::string path = TempPath("ok.vvckpt"), bad = TempPath("flipped.vvckpt");
  VulcanVoxel net(1);
  SaveCheckpoint(path, net, nullptr, {});
  std::string data = Slurp(path);
  data[data.size() / 2] ^= 0x40;
  Spit(bad, data);
  EXPECT_THAT(LoadError(bad), HasSubstr("the checkpoint is damaged"));
}

TEST(CheckpointTest, RefusesAnotherFile) {
  const std::string path = TempPath("text.vvckpt");
  Spit(path, "hello\n");
  EXPECT_EQ(LoadError(path), path + ": header = \"hello\", not a VulcanVoxel checkpoint (must start "
                                    "with \"stowsim-vulcanvoxel-checkpoint\")");
}

}  // namespace
}  // namespace stowsim::model
