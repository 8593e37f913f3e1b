// Checkpoints: round trip, the file is a torch archive with an XXH3 trailer,
// and refusing another architecture or format, a format-1 file, a truncated or
// damaged file; the weights-only export, what a model records of its training
// data, and a predictor refusing a model of another voxel layout.
#include "model/checkpoint.h"

#include <xxhash.h>

#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/errors.h"
#include "core/voxel_grid.h"
#include "model/internal/checkpoint_archive.h"
#include "model/predictor.h"
#include "model/trainer.h"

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
  meta.history = {{1, 0.5, 0.6, 0.1, 0.05, 12.5, 1e-3}, {2, 0.4, 0.5, 0.2, 0.11, 13.0, 5e-4}};
  meta.schedule = "plateau";
  meta.patience = 4;
  meta.lr_patience = 2;
  meta.lr_factor = 0.25;
  meta.min_lr_fraction = 0.05;
  meta.max_epochs = 30;
  SaveCheckpoint(path, a, &adam, meta);
  VulcanVoxel b(2);
  torch::optim::Adam adam_b(b->parameters(), torch::optim::AdamOptions(1e-3));
  const CheckpointMeta r = LoadCheckpoint(path, b, &adam_b);
  EXPECT_EQ(r.epochs_done, 2);
  EXPECT_EQ(r.seed, 99u);
  ASSERT_EQ(r.history.size(), 2u);
  EXPECT_DOUBLE_EQ(r.history[1].val_blade_iou, 0.11);
  EXPECT_DOUBLE_EQ(r.history[1].lr, 5e-4);
  EXPECT_EQ(r.schedule, "plateau");
  EXPECT_EQ(r.patience, 4);
  EXPECT_EQ(r.lr_patience, 2);
  EXPECT_DOUBLE_EQ(r.lr_factor, 0.25);
  EXPECT_DOUBLE_EQ(r.min_lr_fraction, 0.05);
  EXPECT_EQ(r.max_epochs, 30);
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

/// A checkpoint as this stowsim writes it with a VulcanVoxel of seed 1, one
/// Adam step taken (so the optimizer holds state) and TrainingData recorded.
CheckpointMeta SaveTrained(const std::string& path, VulcanVoxel& net) {
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(1e-3));
  const torch::Tensor x = torch::zeros({1, kTensorChannels, kVoxels, kVoxels, kVoxels});
  net->forward(x).sum().backward();
  adam.step();
  CheckpointMeta meta;
  meta.epochs_done = 2;
  meta.seed = 7;
  meta.history = {{1, 0.5, 0.6, 0.1, 0.05, 12.5}, {2, 0.4, 0.5, 0.2, 0.11, 13.0}};
  meta.data.data_versions = {3};
  meta.data.voxel_grid = VoxelGridDescriptor();
  meta.data.voxel_channels = VoxelChannelsDescriptor();
  meta.data.perception = "voxel 0.004 m";
  SaveCheckpoint(path, net, &adam, meta);
  return meta;
}

TEST(CheckpointTest, WeightsOnlyExportKeepsWeightsAndMetaAndDropsTheOptimizer) {
  const std::string run = TempPath("run.vvckpt"), out = TempPath("exported.vvckpt");
  VulcanVoxel net(1);
  const CheckpointMeta saved = SaveTrained(run, net);
  const CheckpointMeta exported = ExportWeightsOnly(run, out);
  EXPECT_TRUE(exported.weights_only);
  EXPECT_FALSE(ReadCheckpointMeta(run).weights_only);
  // Adam keeps two moments per weight: the export is about a third of the run's file.
  EXPECT_LT(fs::file_size(out) * 2, fs::file_size(run));
  torch::serialize::InputArchive archive;
  archive.load_from(out);
  torch::serialize::InputArchive optimizer;
  EXPECT_FALSE(archive.try_read("optimizer", optimizer));

  VulcanVoxel back(2);
  const CheckpointMeta read = LoadCheckpoint(out, back);
  EXPECT_TRUE(read.weights_only);
  EXPECT_EQ(read.epochs_done, saved.epochs_done);
  EXPECT_EQ(read.seed, saved.seed);
  ASSERT_EQ(read.history.size(), 2u);
  EXPECT_DOUBLE_EQ(read.history[1].val_loss, 0.5);
  EXPECT_EQ(read.data.data_versions, saved.data.data_versions);
  EXPECT_EQ(read.data.voxel_grid, saved.data.voxel_grid);
  EXPECT_EQ(read.data.voxel_channels, saved.data.voxel_channels);
  EXPECT_EQ(read.data.perception, saved.data.perception);
  EXPECT_EQ(WeightsDigest(*back), WeightsDigest(*net));
}

TEST(CheckpointTest, ACheckpointFromBeforeTrainingDataReadsAsNotRecorded) {
  // The fields a format-2 checkpoint had before TrainingData, nothing more.
  const std::string path = TempPath("before.vvckpt");
  VulcanVoxel net(1);
  torch::serialize::OutputArchive archive;
  archive.write("format", c10::IValue(std::string("stowsim-vulcanvoxel-checkpoint")));
  archive.write("format_version", c10::IValue(int64_t{2}));
  archive.write("architecture", c10::IValue(VulcanVoxelImpl::Descriptor()));
  for (const char* key : {"epochs_done", "seed", "batch"}) {
    archive.write(key, c10::IValue(int64_t{1}));
  }
  archive.write("lr", c10::IValue(1e-4));
  archive.write("val_fraction", c10::IValue(0.1));
  archive.write("history_epoch", c10::IValue(std::vector<int64_t>{1}));
  for (const char* key : {"history_train_loss", "history_val_loss", "history_val_blade_dice",
                          "history_val_blade_iou", "history_samples_per_s"}) {
    archive.write(key, c10::IValue(std::vector<double>{0.5}));
  }
  torch::serialize::OutputArchive weights;
  net->save(weights);
  archive.write("model", weights);
  std::ostringstream bytes;
  archive.save_to(bytes);
  Spit(path, internal::Sealed(bytes.str()));
  const CheckpointMeta meta = ReadCheckpointMeta(path);
  EXPECT_EQ(meta.epochs_done, 1);
  EXPECT_TRUE(meta.data.data_versions.empty());
  EXPECT_EQ(meta.data.voxel_grid, "");
  EXPECT_FALSE(meta.weights_only);
  // Nor the schedule: a constant learning rate, the run's, and no early stopping.
  EXPECT_EQ(meta.schedule, "constant");
  EXPECT_EQ(meta.patience, 0);
  EXPECT_EQ(meta.max_epochs, 0);
  ASSERT_EQ(meta.history.size(), 1u);
  EXPECT_DOUBLE_EQ(meta.history[0].lr, 1e-4);
  EXPECT_NO_THROW(Predictor p(path));
}

TEST(CheckpointTest, APredictorRefusesAModelOfAnotherVoxelLayout) {
  const std::string path = TempPath("grid.vvckpt");
  VulcanVoxel net(1);
  CheckpointMeta meta;
  meta.data.voxel_grid = "16^3 cells of 0.01875 m from (0, -0.15, 0) m in B, [x][y][z] C order";
  meta.data.voxel_channels = VoxelChannelsDescriptor();
  SaveCheckpoint(path, net, nullptr, meta);
  try {
    Predictor p(path);
    FAIL() << "a model of another grid was loaded";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ": voxel_grid = \"" + meta.data.voxel_grid +
                  "\", the model was trained on voxels of another layout; this stowsim's is \"" +
                  VoxelGridDescriptor() + "\"");
  }
  meta.data.voxel_grid = VoxelGridDescriptor();
  meta.data.voxel_channels = "O_occupy,O_object";
  SaveCheckpoint(path, net, nullptr, meta);
  try {
    Predictor p(path);
    FAIL() << "a model of other channels was loaded";
  } catch (const InputError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr(": voxel_channels = \"O_occupy,O_object\""));
  }
}

}  // namespace
}  // namespace stowsim::model
