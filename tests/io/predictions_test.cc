// Prediction files (io/predictions.h, docs/predictions.md): a round
// trip (the optional inputs, inference_ms, teacher and blade occupancy
// included; absent, they read as unknown / empty), and each refused input with
// its message. Bad files are written the way
// a third-party writer (h5py) would, through the raw HDF5 adapter.
#include "io/predictions.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/voxel_grid.h"
#include "io/internal/hdf5_file.h"
#include "tests/testing/raw_predictions.h"

namespace stowsim::io {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

std::string TempPath(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "stowsim_predictions_test";
  fs::create_directories(dir);
  return (dir / name).string();
}

PredictedPlacement Placement(double y, double roll, double b, double score) {
  return {StraightPlacement(-0.02, y, 0.1, roll, b), score};
}

PredictionFile Example() {
  PredictionFile f;
  f.method = "VulcanVoxel";
  f.k = 2;
  f.candidates = 3;
  f.dataset = "test data";
  EpisodePrediction a;
  a.episode = 3;
  a.content_hash = "0123456789abcdef0123456789abcdef";
  a.top_k = {Placement(0.01, 0.3, 0.2, 5.0), Placement(-0.05, 1.2, 0.15, 2.5)};
  a.candidates = {Placement(0.01, 0.3, 0.2, 5.0), Placement(-0.05, 1.2, 0.15, 2.5),
                  Placement(0.07, 0.0, 0.1, 1.0)};
  EpisodePrediction b;
  b.episode = 9;  // no candidates, one top placement
  b.top_k = {Placement(0.0, 0.0, 0.0, 0.0)};
  f.episodes = {a, b};
  return f;
}

/// Writes a file whose episodes all have the one top-k placement (pose,
/// extension) of raw numbers.
void WriteRaw(const std::string& path, const std::vector<uint64_t>& episodes,
              const std::array<double, 7>& pose, double extension) {
  testing::WriteRawPredictions(
      path, episodes, std::vector<std::array<double, 7>>(episodes.size(), pose), extension);
}

std::string ReadError(const std::string& path) {
  try {
    ReadPredictions(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

constexpr std::array<double, 7> kGoodPose = {-0.02, 0.0, 0.1, 1, 0, 0, 0};

TEST(PredictionsTest, RoundTrip) {
  const std::string path = TempPath("round_trip.h5");
  const PredictionFile f = Example();
  WritePredictions(path, f);
  const PredictionFile r = ReadPredictions(path);
  EXPECT_EQ(r.method, "VulcanVoxel");
  EXPECT_EQ(r.dataset, "test data");
  EXPECT_EQ(r.k, 2);
  EXPECT_EQ(r.candidates, 3);
  ASSERT_EQ(r.episodes.size(), 2u);
  for (size_t e = 0; e < 2; ++e) {
    const EpisodePrediction& a = f.episodes[e];
    const EpisodePrediction& b = r.episodes[e];
    EXPECT_EQ(a.episode, b.episode);
    EXPECT_EQ(a.content_hash, b.content_hash);
    ASSERT_EQ(a.top_k.size(), b.top_k.size());
    ASSERT_EQ(a.candidates.size(), b.candidates.size());
    for (size_t i = 0; i < a.top_k.size(); ++i) {
      EXPECT_TRUE(a.top_k[i].placement.X_BP.isApprox(b.top_k[i].placement.X_BP, 1e-12));
      EXPECT_EQ(a.top_k[i].placement.extension, b.top_k[i].placement.extension);
      EXPECT_EQ(a.top_k[i].score, b.top_k[i].score);
    }
    for (size_t i = 0; i < a.candidates.size(); ++i) {
      EXPECT_TRUE(a.candidates[i].placement.X_BP.isApprox(b.candidates[i].placement.X_BP, 1e-12));
    }
  }
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST(PredictionsTest, RoundTripOfInputsAndInferenceTime) {
  const std::string path = TempPath("round_trip_methods.h5");
  PredictionFile f = Example();
  f.inputs = "6 × 32³ voxels → O_blade (masked autoencoder) → pose";
  f.inference_ms = 12.375;
  WritePredictions(path, f);
  const PredictionFile r = ReadPredictions(path);
  EXPECT_EQ(r.inputs, f.inputs);
  EXPECT_EQ(r.inference_ms, 12.375);
  // Zero is a known time, not unknown.
  f.inference_ms = 0;
  WritePredictions(path, f);
  EXPECT_EQ(ReadPredictions(path).inference_ms, 0.0);
}

TEST(PredictionsTest, AbsentInputsAndInferenceTimeReadAsUnknown) {
  // A file written without them (schema 1 as before) and one with unknown
  // values in memory: no attributes on disk, "" and NaN when read.
  const std::string raw = TempPath("raw_unknown.h5"), written = TempPath("written_unknown.h5");
  WriteRaw(raw, {4}, kGoodPose, 0.1);
  WritePredictions(written, Example());
  for (const std::string& path : {raw, written}) {
    const PredictionFile r = ReadPredictions(path);
    EXPECT_EQ(r.inputs, "") << path;
    EXPECT_TRUE(std::isnan(r.inference_ms)) << path;
  }
  internal::Hdf5Session session;
  const internal::Node root = internal::Node::OpenFile(written);
  EXPECT_FALSE(root.HasAttribute("inputs"));
  EXPECT_FALSE(root.HasAttribute("inference_ms"));
}

/// A 32³ grid with the voxels (ix, iy, iz) of `cells` set to 1.
std::vector<uint8_t> Grid(const std::vector<std::array<int, 3>>& cells) {
  std::vector<uint8_t> g(kVoxelCount, 0);
  for (const auto& [ix, iy, iz] : cells) g[VoxelIndex(ix, iy, iz)] = 1;
  return g;
}

TEST(PredictionsTest, RoundTripOfOccupancyAndTeacher) {
  const std::string path = TempPath("round_trip_occupancy.h5");
  PredictionFile f = Example();
  f.method = "VV Distill";
  f.teacher = "VulcanVoxel";
  f.episodes[0].blade_occupancy = Grid({{0, 0, 0}, {3, 16, 7}, {31, 31, 31}});
  f.episodes[1].blade_occupancy = Grid({});  // an empty prediction is still a prediction
  WritePredictions(path, f);
  const PredictionFile r = ReadPredictions(path);
  EXPECT_EQ(r.teacher, "VulcanVoxel");
  ASSERT_EQ(r.episodes.size(), 2u);
  EXPECT_TRUE(HasBladeOccupancy(r));
  for (size_t e = 0; e < 2; ++e) {
    EXPECT_EQ(r.episodes[e].blade_occupancy, f.episodes[e].blade_occupancy) << e;
  }
  // On disk: one grid per episode in the dataset's voxel shape.
  internal::Hdf5Session session;
  const internal::Node root = internal::Node::OpenFile(path);
  EXPECT_EQ(root.Dims("blade_occupancy"), (std::vector<hsize_t>{2, 32, 32, 32}));
  EXPECT_EQ(root.StringAttribute("teacher"), "VulcanVoxel");
}

TEST(PredictionsTest, FileWithoutOccupancyOrTeacherReadsEmpty) {
  // A file written before occupancy existed (the raw writer) and one written
  // now without it: no dataset or attribute on disk, empty when read.
  const std::string raw = TempPath("raw_no_occupancy.h5"), written = TempPath("no_occupancy.h5");
  WriteRaw(raw, {4, 6}, kGoodPose, 0.1);
  WritePredictions(written, Example());
  for (const std::string& path : {raw, written}) {
    const PredictionFile r = ReadPredictions(path);
    EXPECT_EQ(r.teacher, "") << path;
    EXPECT_FALSE(HasBladeOccupancy(r)) << path;
    for (const EpisodePrediction& e : r.episodes) EXPECT_TRUE(e.blade_occupancy.empty()) << path;
  }
  internal::Hdf5Session session;
  const internal::Node root = internal::Node::OpenFile(written);
  EXPECT_FALSE(root.Has("blade_occupancy"));
  EXPECT_FALSE(root.HasAttribute("teacher"));
}

TEST(PredictionsTest, RefusesOccupancyOfTheWrongShape) {
  const std::string path = TempPath("occupancy_shape.h5");
  testing::WriteRawPredictions(path, {4}, {kGoodPose}, 0.1, [](const internal::Node& root) {
    const std::vector<uint8_t> small(16 * 16 * 16, 0);
    root.WriteArray("blade_occupancy", {1, 16, 16, 16}, small.data());
  });
  EXPECT_EQ(ReadError(path), path +
                                 ": blade_occupancy = shape 1 x 16 x 16 x 16, must be episodes (1) "
                                 "x 32 x 32 x 32: one voxel grid per episode (core/voxel_grid.h)");
}

TEST(PredictionsTest, RefusesOccupancyValuesOtherThanZeroOrOne) {
  const std::string path = TempPath("occupancy_value.h5");
  testing::WriteRawPredictions(
      path, {4, 8}, {kGoodPose, kGoodPose}, 0.1, [](const internal::Node& root) {
        std::vector<uint8_t> grids(2 * kVoxelCount, 0);
        grids[VoxelIndex(5, 5, 5)] = 1;                // episode 4: fine
        grids[kVoxelCount + VoxelIndex(1, 2, 3)] = 2;  // episode 8: neither 0 nor 1
        root.WriteArray("blade_occupancy", {2, 32, 32, 32}, grids.data());
      });
  EXPECT_EQ(ReadError(path),
            path +
                ": episode 8 blade_occupancy[1, 2, 3] = 2, must be 0 or 1 (O_blade thresholded "
                "at 0.5)");
}

TEST(PredictionsTest, RefusesTeacherThatIsNotAString) {
  const std::string path = TempPath("teacher_number.h5");
  testing::WriteRawPredictions(path, {4}, {kGoodPose}, 0.1, [](const internal::Node& root) {
    root.SetAttribute("teacher", 3.0);
  });
  EXPECT_THAT(ReadError(path), HasSubstr(path + ": teacher = "));
  EXPECT_THAT(ReadError(path), HasSubstr("must be a string (the teacher's method name)"));
}

/// The message WritePredictions refuses `f` with.
std::string WriteError(const PredictionFile& f) {
  try {
    WritePredictions(TempPath("never_occupancy.h5"), f);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(PredictionsTest, WriterRejectsMixedMissizedOrBadOccupancyAndSelfTeacher) {
  const std::string at = "WritePredictions: " + TempPath("never_occupancy.h5") + ": ";
  PredictionFile mixed = Example();
  mixed.episodes[0].blade_occupancy = Grid({{1, 1, 1}});
  EXPECT_EQ(WriteError(mixed), at + "episode 9 blade_occupancy = (empty), every episode needs one "
                                    "when any has one (episode 3 has); give all episodes or none");
  PredictionFile size = Example();
  size.episodes[0].blade_occupancy.assign(100, 0);
  size.episodes[1].blade_occupancy = Grid({});
  EXPECT_EQ(WriteError(size), at + "episode 3 blade_occupancy = 100 values, must hold 32768 (32 x "
                                   "32 x 32 voxels, core/voxel_grid.h) or be empty");
  PredictionFile value = Example();
  value.episodes[0].blade_occupancy = Grid({});
  value.episodes[1].blade_occupancy = Grid({});
  value.episodes[1].blade_occupancy[VoxelIndex(31, 0, 2)] = 255;
  EXPECT_EQ(WriteError(value), at + "episode 9 blade_occupancy[31, 0, 2] = 255, must be 0 or 1 "
                                    "(O_blade thresholded at 0.5)");
  PredictionFile self = Example();
  self.teacher = self.method;
  EXPECT_EQ(WriteError(self), at + "teacher = \"VulcanVoxel\", must name another method than the "
                                   "file's own (the student's teacher)");
  EXPECT_FALSE(fs::exists(TempPath("never_occupancy.h5")));
}

TEST(PredictionsTest, RefusesNegativeInferenceTime) {
  const std::string path = TempPath("negative_ms.h5");
  testing::WriteRawPredictions(path, {4}, {kGoodPose}, 0.1, [](const internal::Node& root) {
    root.SetAttribute("inference_ms", -3.5);
  });
  EXPECT_EQ(ReadError(path), path + ": inference_ms = -3.5, must be >= 0 (ms)");
}

TEST(PredictionsTest, RefusesNaNInferenceTime) {
  const std::string path = TempPath("nan_ms.h5");
  testing::WriteRawPredictions(path, {4}, {kGoodPose}, 0.1, [](const internal::Node& root) {
    root.SetAttribute("inference_ms", std::numeric_limits<double>::quiet_NaN());
  });
  EXPECT_EQ(
      ReadError(path),
      path + ": inference_ms = nan, must be finite (ms); leave the attribute out when unknown");
}

TEST(PredictionsTest, RefusesInferenceTimeThatIsNotANumber) {
  const std::string path = TempPath("text_ms.h5");
  testing::WriteRawPredictions(path, {4}, {kGoodPose}, 0.1, [](const internal::Node& root) {
    root.SetAttribute("inference_ms", "fast");
  });
  EXPECT_EQ(ReadError(path), path +
                                 ": inference_ms = (not a number), must be one number (ms), or "
                                 "absent when unknown");
}

TEST(PredictionsTest, WriterRejectsNegativeOrInfiniteInferenceTime) {
  for (double ms : {-1.0, std::numeric_limits<double>::infinity()}) {
    PredictionFile f = Example();
    f.inference_ms = ms;
    EXPECT_THROW(WritePredictions(TempPath("never_ms.h5"), f), std::invalid_argument) << ms;
    EXPECT_FALSE(fs::exists(TempPath("never_ms.h5")));
  }
}

TEST(PredictionsTest, RawWriterIsReadable) {
  const std::string path = TempPath("raw_ok.h5");
  WriteRaw(path, {4}, kGoodPose, 0.1);
  const PredictionFile r = ReadPredictions(path);
  ASSERT_EQ(r.episodes.size(), 1u);
  EXPECT_EQ(r.episodes[0].episode, 4u);
  EXPECT_DOUBLE_EQ(r.episodes[0].top_k[0].placement.extension, 0.1);
}

TEST(PredictionsTest, RefusesNaN) {
  const std::string path = TempPath("nan.h5");
  std::array<double, 7> pose = kGoodPose;
  pose[1] = std::numeric_limits<double>::quiet_NaN();
  WriteRaw(path, {7}, pose, 0.1);
  EXPECT_EQ(ReadError(path), path + ": episode 7 top_k[0].pose[1] = nan, must be finite");
}

TEST(PredictionsTest, RefusesNonUnitQuaternion) {
  const std::string path = TempPath("quat.h5");
  std::array<double, 7> pose = kGoodPose;
  pose[3] = 0.9;
  WriteRaw(path, {7}, pose, 0.1);
  EXPECT_EQ(ReadError(path), path +
                                 ": episode 7 top_k[0].pose[3:7] = quaternion of norm 0.9, must be "
                                 "a unit quaternion [qw, qx, qy, qz] (norm within 1e-3 of 1)");
}

TEST(PredictionsTest, RefusesNegativeExtension) {
  const std::string path = TempPath("ext.h5");
  WriteRaw(path, {7}, kGoodPose, -0.01);
  EXPECT_EQ(ReadError(path), path + ": episode 7 top_k[0].extension = -0.01, must be >= 0 (m)");
}

TEST(PredictionsTest, RefusesDuplicateEpisode) {
  const std::string path = TempPath("dup.h5");
  WriteRaw(path, {5, 5}, kGoodPose, 0.1);
  EXPECT_EQ(ReadError(path),
            path + ": episode = 5, appears twice (entries 0 and 1); each episode may appear once");
}

TEST(PredictionsTest, RefusesTruncatedFile) {
  const std::string good = TempPath("good.h5"), cut = TempPath("cut.h5");
  WritePredictions(good, Example());
  const auto size = fs::file_size(good);
  fs::copy_file(good, cut, fs::copy_options::overwrite_existing);
  fs::resize_file(cut, size / 2);
  EXPECT_THAT(ReadError(cut), HasSubstr(cut + ": file = "));
  EXPECT_THAT(ReadError(cut), HasSubstr("must be a complete stowsim prediction file (HDF5)"));
}

TEST(PredictionsTest, RefusesAShard) {
  const std::string path = TempPath("not_predictions.h5");
  {
    internal::Hdf5Session session;
    internal::Node::CreateFile(path).SetAttribute("format", "stowsim-shard");
  }
  EXPECT_EQ(ReadError(path), path +
                                 ": format = \"stowsim-shard\", not a prediction file: the root "
                                 "attribute must be \"stowsim-predictions\"");
}

TEST(PredictionsTest, WriterRejectsInvalidInput) {
  PredictionFile f = Example();
  f.episodes[1].episode = 3;
  EXPECT_THROW(WritePredictions(TempPath("never.h5"), f), std::invalid_argument);
  EXPECT_FALSE(fs::exists(TempPath("never.h5")));
}

}  // namespace
}  // namespace stowsim::io
