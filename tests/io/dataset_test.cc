// HDF5 shards (io/dataset.h, schema in docs/dataset.md): every field
// survives a write/read round trip, writing is byte-for-byte deterministic, the
// content hash sees every field, damaged or foreign files are refused with an
// InputError naming the file, and h5py reads what we write. The data version
// is written and read back (1 for a shard without the attribute, refused out of
// range), inspect prints it, and CheckDataVersions refuses or notes a mix.
//
// Episodes are real sparse-family scenes (seeds 11 and 12) rendered at
// 640 x 480, with made-up but well-formed labels and affordance sets.
#include "io/dataset.h"

#include "core/version.h"
#include "core/voxel_grid.h"

#include <hdf5.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "core/geometry.h"
#include "generator/generate.h"
#include "sim/scene.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"
#include "tests/testing/data_version.h"
#include "tests/testing/input_error.h"

namespace stowsim::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

/// Episode `index` on a generated scene, with a Corner label and five affordances.
Episode MakeEpisode(const sim::Scene& scene, const sim::RenderOutput& view, uint64_t index) {
  Episode e;
  e.index = index;
  e.seed = scene.seed;
  e.scene = scene;
  e.rgb = view.rgb.clone();
  e.depth = view.depth.clone();
  e.mask = view.mask.clone();
  e.strategy = Strategy::kCorner;
  const double y = 0.01 * static_cast<double>(index % 7) - 0.03;
  e.trajectory = {
      {validator::Primitive::kApproach, StraightPlacement(kRootX, y, 0.05, 0.0, 0.0)},
      {validator::Primitive::kExtendBlade, StraightPlacement(kRootX, y, 0.05, 0.1, 0.21)},
      {validator::Primitive::kWallSeek, StraightPlacement(kRootX, y + 0.02, 0.05, 0.1, 0.21)},
      {validator::Primitive::kLipSeek, StraightPlacement(kRootX, y + 0.02, 0.04, 0.1, 0.23)},
  };
  e.critical_step = 1;
  e.production_cost = 0.63 + 0.01 * static_cast<double>(index);
  const int modes[] = {0, 0, 1, -1, 2};
  for (int i = 0; i < 5; ++i) {
    Affordance a;
    a.strategy = static_cast<Strategy>(i % 3);
    a.y = -0.1 + 0.05 * i;
    a.z = 0.02 + 0.01 * i;
    a.roll = -0.35 + 0.175 * i;
    a.extension = 0.15 + 0.01 * i;
    a.extension_min = a.extension - 0.03;
    a.extension_max = a.extension + 0.02;
    a.cost = 0.1 * i + 0.05;
    a.mode = modes[i];
    e.affordances.push_back(a);
  }
  e.content_hash = ContentHash(e);
  return e;
}

ShardInfo MakeInfo() {
  ShardInfo info;
  info.family = "sparse";
  info.config_yaml = "name: sparse\nitems:\n  count: [1, 4]\n";
  info.base_seed = 0xfedcba9876543210ULL;
  info.shard_index = 1;
  info.shard_count = 4;
  info.first_episode = 10;
  info.episodes_total = 40;
  info.stowsim_version = kVersion;
  return info;
}

using testing::InputErrorOf;

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

bool SameBytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int r = 0; r < a.rows; ++r) {
    if (std::memcmp(a.ptr(r), b.ptr(r), a.cols * a.elemSize()) != 0) return false;
  }
  return true;
}

void ExpectPoseNear(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  EXPECT_LT((a.matrix() - b.matrix()).cwiseAbs().maxCoeff(), 1e-12);
}

/// Overwrites one scalar float64 dataset of a shard in place, with the HDF5 API.
void OverwriteDouble(const std::string& path, const std::string& dataset, double value) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const hid_t d = H5Dopen2(file, dataset.c_str(), H5P_DEFAULT);
  ASSERT_GE(d, 0);
  EXPECT_GE(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &value), 0);
  H5Dclose(d);
  H5Fclose(file);
}

/// Replaces `dataset` of the HDF5 file at `path` by one of shape `dims` and
/// file type `type`, written from `data` (memory type `memory`).
void ReplaceDataset(const std::string& path, const std::string& dataset,
                    const std::vector<hsize_t>& dims, hid_t type, hid_t memory, const void* data) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  ASSERT_GE(H5Ldelete(file, dataset.c_str(), H5P_DEFAULT), 0);
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t d =
      H5Dcreate2(file, dataset.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(d, 0);
  EXPECT_GE(H5Dwrite(d, memory, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), 0);
  H5Dclose(d);
  H5Sclose(space);
  H5Fclose(file);
}

class DatasetTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const sim::SceneConfig config =
        sim::LoadSceneConfig(std::string(STOWSIM_SOURCE_ROOT) + "/scenes/sparse.yaml");
    episodes_ = new std::vector<Episode>();
    for (uint64_t seed : {11, 12}) {
      const sim::Scene scene = sim::GenerateScene(config, seed);
      sim::Renderer renderer(scene.intrinsics.width, scene.intrinsics.height);
      const sim::RenderOutput view =
          sim::RenderScene(scene, &renderer, config.depth_noise, /*noisy=*/true);
      episodes_->push_back(MakeEpisode(scene, view, 10 + episodes_->size()));
    }
  }
  static void TearDownTestSuite() {
    delete episodes_;
    episodes_ = nullptr;
  }

  void SetUp() override {
    dir_ = ::testing::TempDir() + "/dataset_test_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }

  const std::vector<Episode>& episodes() const { return *episodes_; }
  /// Writes the two test episodes as shard 1 of 4 and returns its path.
  std::string WriteTestShard(const std::string& name = ShardFileName(1, 4)) const {
    const std::string path = dir_ + "/" + name;
    WriteShard(path, MakeInfo(), episodes());
    return path;
  }

  static std::vector<Episode>* episodes_;
  std::string dir_;
};

std::vector<Episode>* DatasetTest::episodes_ = nullptr;

TEST(ShardFileNameTest, PadsIndexAndCountToFiveDigits) {
  EXPECT_EQ(ShardFileName(3, 16), "shard-00003-of-00016.h5");
  EXPECT_EQ(ShardFileName(0, 1), "shard-00000-of-00001.h5");
  EXPECT_THROW(ShardFileName(4, 4), std::invalid_argument);
  EXPECT_THROW(ShardFileName(0, 100000), std::invalid_argument);
}

TEST_F(DatasetTest, RoundTripKeepsEveryField) {
  const std::string path = WriteTestShard();
  EXPECT_TRUE(fs::exists(path));
  ShardInfo info;
  const std::vector<Episode> read = ReadShard(path, &info);

  const ShardInfo want = MakeInfo();
  EXPECT_EQ(info.family, want.family);
  EXPECT_EQ(info.config_yaml, want.config_yaml);
  EXPECT_EQ(info.base_seed, want.base_seed);
  EXPECT_EQ(info.shard_index, want.shard_index);
  EXPECT_EQ(info.shard_count, want.shard_count);
  EXPECT_EQ(info.first_episode, want.first_episode);
  EXPECT_EQ(info.episodes_total, want.episodes_total);
  EXPECT_EQ(info.stowsim_version, want.stowsim_version);
  EXPECT_EQ(info.data_version, kDataVersion);

  ASSERT_EQ(read.size(), episodes().size());
  for (size_t i = 0; i < read.size(); ++i) {
    SCOPED_TRACE("episode " + std::to_string(i));
    const Episode& a = episodes()[i];
    const Episode& b = read[i];
    EXPECT_EQ(b.index, a.index);
    EXPECT_EQ(b.seed, a.seed);
    EXPECT_EQ(b.content_hash, a.content_hash);
    // Observation: byte-identical, back in BGR order.
    EXPECT_TRUE(SameBytes(b.rgb, a.rgb));
    EXPECT_TRUE(SameBytes(b.depth, a.depth));
    EXPECT_TRUE(SameBytes(b.mask, a.mask));
    // Scene.
    EXPECT_EQ(b.scene.family, a.scene.family);
    EXPECT_EQ(b.scene.seed, a.scene.seed);
    EXPECT_EQ(b.scene.intrinsics.K(), a.scene.intrinsics.K());
    EXPECT_EQ(b.scene.intrinsics.width, a.scene.intrinsics.width);
    ExpectPoseNear(b.scene.X_BC, a.scene.X_BC);
    EXPECT_EQ(b.scene.gcu, a.scene.gcu);
    EXPECT_EQ(b.scene.rejections.by_reason, a.scene.rejections.by_reason);
    ASSERT_EQ(b.scene.items.size(), a.scene.items.size());
    for (size_t k = 0; k < a.scene.items.size(); ++k) {
      EXPECT_EQ(b.scene.items[k].family, a.scene.items[k].family);
      EXPECT_EQ(b.scene.items[k].scale, a.scene.items[k].scale);
      EXPECT_EQ(fs::weakly_canonical(b.scene.items[k].mesh_path),
                fs::weakly_canonical(a.scene.items[k].mesh_path));
      ExpectPoseNear(b.scene.items[k].X_BI, a.scene.items[k].X_BI);
    }
    for (int f = 0; f < kNumWallFaces; ++f)
      EXPECT_EQ(b.scene.walls[f].vertices, a.scene.walls[f].vertices);
    // Label.
    EXPECT_EQ(b.strategy, a.strategy);
    ASSERT_EQ(b.trajectory.size(), a.trajectory.size());
    for (size_t t = 0; t < a.trajectory.size(); ++t) {
      EXPECT_EQ(b.trajectory[t].primitive, a.trajectory[t].primitive);
      ExpectPoseNear(b.trajectory[t].placement.X_BP, a.trajectory[t].placement.X_BP);
      EXPECT_EQ(b.trajectory[t].placement.extension, a.trajectory[t].placement.extension);
    }
    EXPECT_EQ(b.critical_step, a.critical_step);
    EXPECT_EQ(b.production_cost, a.production_cost);
    // Affordances: exactly equal, field by field.
    ASSERT_EQ(b.affordances.size(), a.affordances.size());
    for (size_t k = 0; k < a.affordances.size(); ++k) {
      const Affordance& x = a.affordances[k];
      const Affordance& y = b.affordances[k];
      EXPECT_EQ(y.strategy, x.strategy);
      EXPECT_EQ(y.y, x.y);
      EXPECT_EQ(y.z, x.z);
      EXPECT_EQ(y.roll, x.roll);
      EXPECT_EQ(y.extension, x.extension);
      EXPECT_EQ(y.extension_min, x.extension_min);
      EXPECT_EQ(y.extension_max, x.extension_max);
      EXPECT_EQ(y.cost, x.cost);
      EXPECT_EQ(y.mode, x.mode);
    }
  }
}

// Reading turns each stored [x, y, z, qw, qx, qy, qz] back into an Isometry3d,
// which can move the last bit of a quaternion, so a read episode's recomputed
// ContentHash may differ from the stored one (docs/dataset.md). What must hold:
// read episodes carry the stored hash, and once rehashed they write and read
// back again like any other episode.
TEST_F(DatasetTest, ReadEpisodesCanBeRehashedAndRewritten) {
  std::vector<Episode> read = ReadShard(WriteTestShard());
  ASSERT_EQ(read.size(), episodes().size());
  for (Episode& e : read) e.content_hash = ContentHash(e);
  const std::string again = dir_ + "/" + ShardFileName(0, 1);
  WriteShard(again, MakeInfo(), read);
  const std::vector<Episode> twice = ReadShard(again);
  ASSERT_EQ(twice.size(), read.size());
  for (size_t i = 0; i < read.size(); ++i) {
    EXPECT_EQ(twice[i].content_hash, read[i].content_hash);
    EXPECT_TRUE(SameBytes(twice[i].rgb, episodes()[i].rgb));
    ExpectPoseNear(twice[i].scene.X_BC, episodes()[i].scene.X_BC);
    ExpectPoseNear(twice[i].critical().placement.X_BP, episodes()[i].critical().placement.X_BP);
  }
}

TEST_F(DatasetTest, SummaryMatchesTheEpisodes) {
  ShardInfo info;
  const std::vector<EpisodeSummary> summary = ReadShardSummary(WriteTestShard(), &info);
  EXPECT_EQ(info.family, "sparse");
  ASSERT_EQ(summary.size(), episodes().size());
  for (size_t i = 0; i < summary.size(); ++i) {
    const Episode& e = episodes()[i];
    EXPECT_EQ(summary[i].index, e.index);
    EXPECT_EQ(summary[i].seed, e.seed);
    EXPECT_EQ(summary[i].strategy, e.strategy);
    EXPECT_EQ(summary[i].gcu, e.scene.gcu);
    EXPECT_EQ(summary[i].production_cost, e.production_cost);
    EXPECT_EQ(summary[i].items, static_cast<int>(e.scene.items.size()));
    EXPECT_EQ(summary[i].affordances, 5);
    EXPECT_EQ(summary[i].modes, 3);  // labels {0, 0, 1, -1, 2}: noise is not a mode
    EXPECT_EQ(summary[i].rejections, e.scene.rejections.Total());
    EXPECT_EQ(summary[i].content_hash, e.content_hash);
  }
}

TEST_F(DatasetTest, TwoWritesAreByteIdentical) {
  const std::string a = WriteTestShard("shard-00000-of-00002.h5");
  // Straddle a second boundary: object timestamps (seconds) must not be stored.
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  const std::string b = WriteTestShard("shard-00001-of-00002.h5");
  const std::string bytes_a = ReadBytes(a), bytes_b = ReadBytes(b);
  EXPECT_GT(bytes_a.size(), 0u);
  EXPECT_TRUE(bytes_a == bytes_b) << "sizes " << bytes_a.size() << " and " << bytes_b.size();
}

TEST_F(DatasetTest, NoTemporaryFileIsLeftBehind) {
  WriteTestShard();
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_EQ(entry.path().filename().string().rfind(".tmp-", 0), std::string::npos);
}

TEST_F(DatasetTest, WriteRefusesAStaleContentHash) {
  std::vector<Episode> stale = {episodes()[0]};
  stale[0].production_cost += 0.5;  // content_hash not updated
  const std::string path = dir_ + "/" + ShardFileName(0, 1);
  EXPECT_THROW(WriteShard(path, MakeInfo(), stale), std::invalid_argument);
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(DatasetTest, StreamedShardAppearsOnlyWhenCommitted) {
  const std::string path = dir_ + "/" + ShardFileName(1, 4);
  {
    ShardWriter writer(path, MakeInfo(), episodes().size());
    writer.Append(episodes()[0]);
    EXPECT_FALSE(fs::exists(path)) << "a half-written shard must not carry its final name";
    EXPECT_TRUE(ListShards(dir_).empty());
    // Destroyed here without Commit (an exception or a stopped run).
  }
  EXPECT_TRUE(fs::is_empty(dir_)) << "the temporary file must be removed";

  ShardWriter writer(path, MakeInfo(), episodes().size());
  for (const Episode& e : episodes()) writer.Append(e);
  EXPECT_FALSE(fs::exists(path));
  writer.Commit();
  ASSERT_TRUE(fs::exists(path));
  const std::string whole = WriteTestShard(ShardFileName(2, 4));
  EXPECT_TRUE(ReadBytes(path) == ReadBytes(whole)) << "streamed and whole writes must agree";
}

TEST_F(DatasetTest, StreamedShardRefusesAShortCountAndAnOutOfOrderEpisode) {
  const std::string path = dir_ + "/" + ShardFileName(0, 1);
  {
    ShardWriter writer(path, MakeInfo(), episodes().size() + 1);
    for (const Episode& e : episodes()) writer.Append(e);
    EXPECT_THROW(writer.Commit(), std::invalid_argument);
  }
  EXPECT_TRUE(fs::is_empty(dir_));
  {
    ShardWriter writer(path, MakeInfo(), 2);
    writer.Append(episodes()[1]);
    EXPECT_THROW(writer.Append(episodes()[0]), std::invalid_argument);
  }
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(DatasetTest, ContentHashChangesWithAnySingleField) {
  const Episode& base = episodes()[0];
  const std::string hash = ContentHash(base);
  EXPECT_EQ(hash, base.content_hash);
  EXPECT_EQ(hash.size(), 32u);
  EXPECT_EQ(hash.find_first_not_of("0123456789abcdef"), std::string::npos);

  const auto changed = [&](const std::function<void(Episode*)>& edit) {
    Episode e = base;
    e.rgb = base.rgb.clone();
    e.depth = base.depth.clone();
    e.mask = base.mask.clone();
    edit(&e);
    return ContentHash(e) != hash;
  };
  EXPECT_TRUE(changed([](Episode* e) { e->index += 1; }));
  EXPECT_TRUE(changed([](Episode* e) { e->seed += 1; }));
  EXPECT_TRUE(changed([](Episode* e) { e->rgb.at<cv::Vec3b>(240, 320)[0] ^= 1; }));
  EXPECT_TRUE(changed([](Episode* e) { e->depth.at<float>(100, 100) += 1e-4f; }));
  EXPECT_TRUE(changed([](Episode* e) { e->mask.at<uint8_t>(10, 10) ^= 1; }));
  EXPECT_TRUE(changed([](Episode* e) { e->scene.items[0].X_BI.translation().x() += 1e-9; }));
  EXPECT_TRUE(changed([](Episode* e) { e->scene.walls[4].vertices[7].x() += 1e-9; }));
  EXPECT_TRUE(changed([](Episode* e) { e->scene.gcu += 1e-12; }));
  EXPECT_TRUE(changed([](Episode* e) { e->strategy = Strategy::kWall; }));
  EXPECT_TRUE(
      changed([](Episode* e) { e->trajectory[2].placement.X_BP.translation().y() += 1e-9; }));
  EXPECT_TRUE(changed([](Episode* e) { e->trajectory[3].placement.extension += 1e-9; }));
  EXPECT_TRUE(
      changed([](Episode* e) { e->trajectory[0].primitive = validator::Primitive::kItemPush; }));
  EXPECT_TRUE(changed([](Episode* e) { e->critical_step = 2; }));
  EXPECT_TRUE(changed([](Episode* e) { e->production_cost += 1e-9; }));
  EXPECT_TRUE(changed([](Episode* e) { e->affordances[1].cost += 1e-9; }));
  EXPECT_TRUE(changed([](Episode* e) { e->affordances[1].mode = 4; }));
  EXPECT_TRUE(changed([](Episode* e) { e->affordances[4].extension_max += 1e-9; }));
  EXPECT_TRUE(changed([](Episode* e) { e->affordances.pop_back(); }));
  // Not stored, so not hashed.
  EXPECT_FALSE(changed([](Episode* e) { e->content_hash = "x"; }));
}

TEST_F(DatasetTest, TruncatedShardIsRefused) {
  const std::string bytes = ReadBytes(WriteTestShard());
  const std::string cut = dir_ + "/cut.h5";
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  const std::string message = InputErrorOf([&] { ReadShard(cut); });
  EXPECT_THAT(message, HasSubstr(cut + ": file = "));
  EXPECT_THAT(message, HasSubstr("truncated"));
  EXPECT_THAT(InputErrorOf([&] { ReadShardSummary(cut); }), HasSubstr(cut));
}

TEST_F(DatasetTest, ForeignHdf5FileIsRefused) {
  const std::string path = dir_ + "/weather.h5";
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const hsize_t dims[1] = {4};
  const double temperature[4] = {11.5, 12.0, 9.25, 7.0};
  const hid_t space = H5Screate_simple(1, dims, nullptr);
  const hid_t d =
      H5Dcreate2(file, "temperature", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, temperature);
  H5Dclose(d);
  H5Sclose(space);
  H5Fclose(file);
  EXPECT_THAT(InputErrorOf([&] { ReadShard(path); }),
              HasSubstr(path + ": format = (missing), not a stowsim shard"));
  EXPECT_THAT(InputErrorOf([&] { ReadShardSummary(path); }), HasSubstr(path + ": format"));
}

TEST_F(DatasetTest, TextFileIsRefused) {
  const std::string path = dir_ + "/" + ShardFileName(0, 1);
  std::ofstream(path) << "episode,seed\n0,11\n";
  EXPECT_THAT(InputErrorOf([&] { ReadShard(path); }),
              HasSubstr(path + ": file = not an HDF5 file"));
}

TEST_F(DatasetTest, MissingFileIsRefused) {
  const std::string path = dir_ + "/nothing.h5";
  EXPECT_THAT(InputErrorOf([&] { ReadShard(path); }), HasSubstr(path + ": file = "));
}

TEST_F(DatasetTest, UnknownSchemaVersionIsRefused) {
  const std::string path = WriteTestShard();
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const hid_t attribute = H5Aopen(file, "stowsim_schema_version", H5P_DEFAULT);
  ASSERT_GE(attribute, 0);
  const int version = 7;
  EXPECT_GE(H5Awrite(attribute, H5T_NATIVE_INT, &version), 0);
  H5Aclose(attribute);
  H5Fclose(file);
  const std::string want = path + ": stowsim_schema_version = 7, this stowsim reads version 1";
  EXPECT_THAT(InputErrorOf([&] { ReadShard(path); }), HasSubstr(want));
  EXPECT_THAT(InputErrorOf([&] { ReadShardSummary(path); }), HasSubstr(want));
}

using stowsim::testing::SetDataVersion;

TEST_F(DatasetTest, DataVersionIsWrittenAndReadBack) {
  const std::string path = WriteTestShard();
  ShardInfo info, summary_info;
  ReadShard(path, &info);
  EXPECT_EQ(info.data_version, kDataVersion);
  ReadShardSummary(path, &summary_info);
  EXPECT_EQ(summary_info.data_version, kDataVersion);

  // An older version is written as given; the episodes and their hashes do not change.
  ShardInfo old = MakeInfo();
  old.data_version = 1;
  const std::string older = dir_ + "/" + ShardFileName(2, 4);
  WriteShard(older, old, episodes());
  const std::vector<Episode> read = ReadShard(older, &info);
  EXPECT_EQ(info.data_version, 1);
  ASSERT_EQ(read.size(), episodes().size());
  // ReadShard has recomputed each hash from the stored fields.
  for (size_t i = 0; i < read.size(); ++i) {
    EXPECT_EQ(read[i].content_hash, episodes()[i].content_hash);
  }
  old.data_version = kDataVersion + 1;
  EXPECT_THROW(WriteShard(dir_ + "/" + ShardFileName(3, 4), old, episodes()),
               std::invalid_argument);
}

TEST_F(DatasetTest, ShardWithoutDataVersionReadsAsVersionOne) {
  const std::string path = WriteTestShard();
  SetDataVersion(path, std::nullopt);
  ShardInfo info;
  EXPECT_EQ(ReadShard(path, &info).size(), episodes().size());
  EXPECT_EQ(info.data_version, 1);
  info = {};
  ReadShardSummary(path, &info);
  EXPECT_EQ(info.data_version, 1);
  const std::vector<ShardVersion> versions = OpenDatasets({dir_}).versions();
  ASSERT_EQ(versions.size(), 1u);
  EXPECT_EQ(versions[0].dir, dir_);
  EXPECT_EQ(versions[0].shard, path);
  EXPECT_EQ(versions[0].data_version, 1);
}

TEST_F(DatasetTest, DataVersionOutOfRangeIsRefused) {
  const std::string path = WriteTestShard();
  for (const int version : {0, kDataVersion + 1}) {
    SetDataVersion(path, version);
    const std::string want = path + ": data_version = " + std::to_string(version) +
                             ", this stowsim reads data versions 1 to " +
                             std::to_string(kDataVersion);
    EXPECT_EQ(InputErrorOf([&] { ReadShard(path); }), want);
    EXPECT_EQ(InputErrorOf([&] { ReadShardSummary(path); }), want);
    EXPECT_EQ(InputErrorOf([&] { OpenDatasets({dir_}); }), want);
  }
}

TEST_F(DatasetTest, InspectPrintsTheDataVersions) {
  WriteTestShard(ShardFileName(0, 4));
  EXPECT_EQ(generator::InspectDataset(dir_).data_versions, (std::map<int, int>{{kDataVersion, 1}}));
  EXPECT_THAT(
      generator::FormatSummary(generator::InspectDataset(dir_)),
      StartsWith("2 episodes in 1 shard(s), data version " + std::to_string(kDataVersion) + "\n"));
  SetDataVersion(WriteTestShard(ShardFileName(1, 4)), std::nullopt);
  EXPECT_THAT(generator::FormatSummary(generator::InspectDataset(dir_)),
              StartsWith("4 episodes in 2 shard(s), mixed data versions 1 (1 shard(s)), " +
                         std::to_string(kDataVersion) + " (1 shard(s))\n"));
}

TEST(CheckDataVersionsTest, OneVersionPassesWithoutANote) {
  EXPECT_EQ(CheckDataVersions({}, false), "");
  EXPECT_EQ(
      CheckDataVersions({{"data/a", "data/a/s0.h5", 2}, {"data/b", "data/b/s0.h5", 2}}, false), "");
}

TEST(CheckDataVersionsTest, DirectoriesOfDifferentVersionsAreRefusedByName) {
  const std::vector<ShardVersion> shards = {
      {"data/a", "data/a/s0.h5", 2}, {"data/a", "data/a/s1.h5", 2}, {"data/b", "data/b/s0.h5", 1}};
  EXPECT_EQ(InputErrorOf([&] { CheckDataVersions(shards, false); }),
            "data/b: data_version = 1, differs from data/a's data_version = 2 (pass "
            "--allow-mixed-versions to mix them)");
  EXPECT_EQ(CheckDataVersions(shards, true),
            "data versions 1 and 2 mixed (--allow-mixed-versions): data/a data_version 2; "
            "data/b data_version 1");
}

TEST(CheckDataVersionsTest, ShardsOfOneDirectoryThatDisagreeAreRefusedByShard) {
  const std::vector<ShardVersion> shards = {
      {"data/a", "data/a/s0.h5", 1}, {"data/a", "data/a/s1.h5", 2}, {"data/a", "data/a/s2.h5", 2}};
  EXPECT_EQ(InputErrorOf([&] { CheckDataVersions(shards, false); }),
            "data/a/s1.h5: data_version = 2, differs from data/a/s0.h5's data_version = 1 (pass "
            "--allow-mixed-versions to mix them)");
  EXPECT_EQ(CheckDataVersions(shards, true),
            "data versions 1 and 2 mixed (--allow-mixed-versions): data/a data_version 1 (1 "
            "shard), 2 (2 shards)");
}

TEST_F(DatasetTest, TamperedEpisodeIsRefused) {
  const std::string path = WriteTestShard();
  OverwriteDouble(path, "episodes/00000011/production_cost", 0.1);
  const std::string message = InputErrorOf([&] { ReadShard(path); });
  EXPECT_THAT(message, HasSubstr(path + ": episodes/00000011/content_hash = " +
                                 episodes()[1].content_hash + ", does not match"));
}

TEST_F(DatasetTest, EmptyAffordanceSetRoundTrips) {
  Episode e = episodes()[0];
  e.affordances.clear();
  e.content_hash = ContentHash(e);
  EXPECT_NE(e.content_hash, episodes()[0].content_hash);
  const std::string path = dir_ + "/" + ShardFileName(0, 1);
  WriteShard(path, MakeInfo(), {e});
  const std::vector<Episode> read = ReadShard(path);
  ASSERT_EQ(read.size(), 1u);
  EXPECT_TRUE(read[0].affordances.empty());
  EXPECT_EQ(read[0].content_hash, e.content_hash);
  const std::vector<EpisodeSummary> summary = ReadShardSummary(path);
  ASSERT_EQ(summary.size(), 1u);
  EXPECT_EQ(summary[0].affordances, 0);
  EXPECT_EQ(summary[0].modes, 0);
}

TEST_F(DatasetTest, PerceptionRoundTripsAndIsHashed) {
  Episode e = episodes()[0];
  EpisodePerception p;
  for (int f = 0; f < kNumWallFaces; ++f)
    p.walls[f] = e.scene.pod.NominalWall(static_cast<WallFace>(f), 7);
  p.walls[0].vertices[24].y() += 0.013;  // a fitted bulge
  p.objects.push_back(BoxMesh(Eigen::Vector3d(0.05, -0.03, 0), Eigen::Vector3d(0.12, 0.04, 0.08)));
  p.objects.push_back(BoxMesh(Eigen::Vector3d(0.15, 0.05, 0), Eigen::Vector3d(0.2, 0.1, 0.05)));
  p.object_ids = {10, 12};
  p.occupy.assign(kVoxelCount, 0);
  p.object.assign(kVoxelCount, 0);
  p.blade.assign(kVoxelCount, 0);
  p.occupy[VoxelIndex(3, 4, 5)] = p.object[VoxelIndex(3, 4, 5)] = 1;
  p.blade[VoxelIndex(20, 16, 9)] = 1;
  e.perception = p;
  e.content_hash = ContentHash(e);
  EXPECT_NE(e.content_hash, episodes()[0].content_hash);
  const std::string path = dir_ + "/" + ShardFileName(0, 1);
  WriteShard(path, MakeInfo(), {e});
  const std::vector<Episode> read = ReadShard(path);
  ASSERT_EQ(read.size(), 1u);
  ASSERT_TRUE(read[0].perception.has_value());
  const EpisodePerception& q = *read[0].perception;
  EXPECT_EQ(q.occupy, p.occupy);
  EXPECT_EQ(q.object, p.object);
  EXPECT_EQ(q.blade, p.blade);
  EXPECT_EQ(q.object_ids, p.object_ids);
  ASSERT_EQ(q.objects.size(), 2u);
  EXPECT_EQ(q.objects[1].triangles, p.objects[1].triangles);
  EXPECT_TRUE(q.objects[1].vertices[5].isApprox(p.objects[1].vertices[5]));
  EXPECT_DOUBLE_EQ(q.walls[0].vertices[24].y(), p.walls[0].vertices[24].y());
  // One voxel flipped changes the hash.
  Episode flipped = e;
  flipped.perception->blade[VoxelIndex(0, 0, 0)] = 1;
  EXPECT_NE(ContentHash(flipped), e.content_hash);
}

TEST_F(DatasetTest, VoxelsAreReadAloneAndRefusedWithoutPerception) {
  Episode with = episodes()[0];
  EpisodePerception p;
  for (int f = 0; f < kNumWallFaces; ++f)
    p.walls[f] = with.scene.pod.NominalWall(static_cast<WallFace>(f), 3);
  p.occupy.assign(kVoxelCount, 0);
  p.object.assign(kVoxelCount, 0);
  p.blade.assign(kVoxelCount, 0);
  p.occupy[VoxelIndex(1, 2, 3)] = 1;
  p.blade[VoxelIndex(30, 16, 9)] = 1;
  with.perception = p;
  with.content_hash = ContentHash(with);
  const std::string path = dir_ + "/" + ShardFileName(0, 1);
  WriteShard(path, MakeInfo(), {with});
  const std::vector<EpisodeVoxels> voxels = ReadShardVoxels(path);
  ASSERT_EQ(voxels.size(), 1u);
  EXPECT_EQ(voxels[0].index, with.index);
  EXPECT_EQ(voxels[0].content_hash, with.content_hash);
  EXPECT_EQ(voxels[0].occupy, p.occupy);
  EXPECT_EQ(voxels[0].object, p.object);
  EXPECT_EQ(voxels[0].blade, p.blade);

  const std::string without = WriteTestShard();  // episodes 10 and 11, no perception
  EXPECT_EQ(InputErrorOf([&] { ReadShardVoxels(without); }),
            without + ": episodes/00000010/perception = (missing), training needs the " +
                "perception voxels of every episode");
}

/// A copy of `e` with a made-up perception group whose voxels depend on `salt`.
Episode WithPerception(Episode e, int salt) {
  EpisodePerception p;
  for (int f = 0; f < kNumWallFaces; ++f)
    p.walls[f] = e.scene.pod.NominalWall(static_cast<WallFace>(f), 3);
  p.occupy.assign(kVoxelCount, 0);
  p.object.assign(kVoxelCount, 0);
  p.blade.assign(kVoxelCount, 0);
  p.occupy[VoxelIndex(1, 2, 3 + salt)] = 1;
  p.object[VoxelIndex(4, 5 + salt, 6)] = 1;
  p.blade[VoxelIndex(30 - salt, 16, 9)] = 1;
  e.perception = p;
  e.content_hash = ContentHash(e);
  return e;
}

TEST_F(DatasetTest, InputsAgreeWithReadShard) {
  // The second episode gets another strategy and critical step, so neither
  // can agree by coincidence.
  Episode second = episodes()[1];
  second.strategy = Strategy::kWall;
  second.critical_step = 3;
  second.content_hash = ContentHash(second);
  const std::vector<Episode> written = {WithPerception(episodes()[0], 0),
                                        WithPerception(second, 1)};
  const std::string path = dir_ + "/" + ShardFileName(0, 1);
  WriteShard(path, MakeInfo(), written);
  const std::vector<Episode> full = ReadShard(path);
  ShardInfo info;
  const std::vector<EpisodeInputs> all = ReadShardInputs(path, {true, true}, &info);
  const std::vector<EpisodeInputs> bare = ReadShardInputs(path, {});
  EXPECT_EQ(info.family, "sparse");
  ASSERT_EQ(full.size(), 2u);
  ASSERT_EQ(all.size(), 2u);
  ASSERT_EQ(bare.size(), 2u);
  for (size_t i = 0; i < full.size(); ++i) {
    SCOPED_TRACE("episode " + std::to_string(i));
    const Episode& e = full[i];
    for (const EpisodeInputs* in : {&all[i], &bare[i]}) {
      EXPECT_EQ(in->index, e.index);
      EXPECT_EQ(in->content_hash, e.content_hash);
      EXPECT_EQ(in->strategy, e.strategy);
      EXPECT_EQ(in->critical.X_BP.matrix(), e.critical().placement.X_BP.matrix());
      EXPECT_EQ(in->critical.extension, e.critical().placement.extension);
      EXPECT_EQ(in->intrinsics.K(), e.scene.intrinsics.K());
      EXPECT_EQ(in->intrinsics.width, e.scene.intrinsics.width);
      EXPECT_EQ(in->intrinsics.height, e.scene.intrinsics.height);
      EXPECT_EQ(in->X_BC.matrix(), e.scene.X_BC.matrix());
    }
    EXPECT_EQ(all[i].strategy, i == 0 ? Strategy::kCorner : Strategy::kWall);
    EXPECT_TRUE(SameBytes(all[i].rgb, e.rgb));
    EXPECT_TRUE(SameBytes(all[i].depth, e.depth));
    EXPECT_TRUE(SameBytes(all[i].mask, e.mask));
    EXPECT_EQ(all[i].occupy, e.perception->occupy);
    EXPECT_EQ(all[i].object, e.perception->object);
    EXPECT_EQ(all[i].blade, e.perception->blade);
    // Without the parts: no images, no voxels.
    EXPECT_TRUE(bare[i].rgb.empty());
    EXPECT_TRUE(bare[i].depth.empty());
    EXPECT_TRUE(bare[i].mask.empty());
    EXPECT_TRUE(bare[i].occupy.empty());
    EXPECT_TRUE(bare[i].object.empty());
    EXPECT_TRUE(bare[i].blade.empty());
  }
  // Images without voxels, and the other way round.
  const std::vector<EpisodeInputs> images = ReadShardInputs(path, {true, false});
  EXPECT_TRUE(SameBytes(images[1].rgb, full[1].rgb));
  EXPECT_TRUE(images[1].blade.empty());
  const std::vector<EpisodeInputs> voxels = ReadShardInputs(path, {false, true});
  EXPECT_TRUE(voxels[1].rgb.empty());
  EXPECT_EQ(voxels[1].blade, full[1].perception->blade);
  // One episode alone, by its dataset index: the same values as in the whole read.
  const EpisodeInputs alone = ReadEpisodeInputs(path, {false, true}, full[1].index);
  EXPECT_EQ(alone.index, full[1].index);
  EXPECT_EQ(alone.strategy, Strategy::kWall);
  EXPECT_EQ(alone.blade, voxels[1].blade);
  EXPECT_EQ(alone.critical.X_BP.matrix(), voxels[1].critical.X_BP.matrix());
  const uint64_t absent = full[1].index + 1000;
  const std::string message = InputErrorOf([&] { ReadEpisodeInputs(path, {false, true}, absent); });
  EXPECT_EQ(message.rfind(path + ": episodes/", 0), 0u) << message;
  EXPECT_NE(message.find(" = (missing), the shard has no episode " + std::to_string(absent)),
            std::string::npos)
      << message;
}

TEST_F(DatasetTest, InputsRefuseMissingVoxelsOnlyWhenAskedFor) {
  const std::string without = WriteTestShard();  // episodes 10 and 11, no perception
  EXPECT_EQ(ReadShardInputs(without, {true, false}).size(), 2u);
  EXPECT_EQ(InputErrorOf([&] {
              ReadShardInputs(without, {false, true});
            }),
            without + ": episodes/00000010/perception = (missing), training needs the " +
                "perception voxels of every episode");
}

TEST_F(DatasetTest, InputsRefuseACriticalStepOutsideTheTrajectory) {
  Episode e = episodes()[0];
  e.critical_step = 4;  // the trajectory has steps 0..3
  e.content_hash = ContentHash(e);
  const std::string path = dir_ + "/" + ShardFileName(0, 1);
  WriteShard(path, MakeInfo(), {e});
  EXPECT_EQ(InputErrorOf([&] { ReadShardInputs(path, {}); }),
            path + ": episodes/00000010/critical_step = 4, must index trajectory (4 steps)");
}

TEST_F(DatasetTest, ADatasetClaimingMoreThanItsFileHoldsIsRefusedBeforeAllocation) {
  // A shard the shard fuzz target damaged: one image's dataspace claims
  // 2^47 bytes (128 TB) in a 200 KB file. Refused by name, nothing allocated.
  const std::string path = dir_ + "/" + ShardFileName(0, 1);
  fs::copy_file(
      std::string(STOWSIM_SOURCE_ROOT) + "/tests/fuzz/known/shard/claims-128-TB-of-pixels.h5", path,
      fs::copy_options::overwrite_existing);
  const std::string error = InputErrorOf([&] { ReadShard(path); });
  EXPECT_THAT(error, HasSubstr(path + ": episodes/"));
  EXPECT_THAT(error, HasSubstr("more than a file of " + std::to_string(fs::file_size(path)) +
                               " bytes holds (deflate packs at most 1032:1): the file is damaged"));
}

TEST_F(DatasetTest, InputsRefuseImagesOfAnotherSizeThanK) {
  // Half-size images with the full-size K: the image methods would crop the
  // wrong part of the view, so the reader refuses them by name.
  Episode e = episodes()[0];
  for (cv::Mat* m : {&e.rgb, &e.depth, &e.mask}) {
    cv::Mat half;
    cv::resize(*m, half, cv::Size(m->cols / 2, m->rows / 2), 0, 0, cv::INTER_NEAREST);
    *m = half;
  }
  e.content_hash = ContentHash(e);
  const std::string path = dir_ + "/" + ShardFileName(0, 1);
  WriteShard(path, MakeInfo(), {e});
  const std::string error = InputErrorOf([&] { ReadShardInputs(path, {true, false}); });
  EXPECT_EQ(error.rfind(path + ": episodes/00000010/rgb = " + std::to_string(e.rgb.cols) + " x " +
                            std::to_string(e.rgb.rows) + ", must be the size K was made for",
                        0),
            0u)
      << error;
}

TEST_F(DatasetTest, InputsRefuseAnRgbImageWithoutThreeChannels) {
  // An RGBA image (4 channels) where the format has RGB: the image methods'
  // crop would read it as something else, so the reader refuses it by name.
  const std::string path = WriteTestShard();
  const cv::Mat& rgb = episodes()[1].rgb;
  const std::vector<hsize_t> dims = {static_cast<hsize_t>(rgb.rows), static_cast<hsize_t>(rgb.cols),
                                     4};
  const std::vector<uint8_t> zeros(dims[0] * dims[1] * dims[2], 0);
  ReplaceDataset(path, "episodes/00000011/rgb", dims, H5T_STD_U8LE, H5T_NATIVE_UINT8, zeros.data());
  const std::string want = path + ": episodes/00000011/rgb = shape [" + std::to_string(dims[0]) +
                           ", " + std::to_string(dims[1]) + ", 4], must be H x W x 3";
  // With the images (the schema's check) and without them (the size check,
  // which reads only the shape).
  EXPECT_EQ(InputErrorOf([&] { ReadShardInputs(path, {true, false}); }), want);
  EXPECT_EQ(InputErrorOf([&] { ReadShardInputs(path, {false, false}); }), want);
}

TEST_F(DatasetTest, DatasetOfTheWrongShapeIsRefusedByName) {
  const std::string path = WriteTestShard();
  const double zeros[8] = {};
  ReplaceDataset(path, "episodes/00000011/items/scale", {2, 4}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                 zeros);
  EXPECT_EQ(InputErrorOf([&] { ReadShard(path); }),
            path + ": episodes/00000011/items/scale = shape [2, 4], must be N x 3 like items/pose");
}

TEST_F(DatasetTest, EmptyShardRoundTrips) {
  const std::string path = dir_ + "/" + ShardFileName(0, 1);
  WriteShard(path, MakeInfo(), {});
  ShardInfo info;
  EXPECT_TRUE(ReadShard(path, &info).empty());
  EXPECT_EQ(info.episodes_total, 40u);
}

TEST_F(DatasetTest, ListShardsIgnoresTemporariesAndOtherFiles) {
  for (const char* name :
       {"shard-00002-of-00004.h5", "shard-00000-of-00004.h5", ".tmp-4242-shard-00001-of-00004.h5",
        "shard-1-of-4.h5", "shard-00003-of-00004.h5.bak", "xshard-00003-of-00004.h5",
        "notes.txt"}) {
    std::ofstream(dir_ + "/" + name) << "x";
  }
  fs::create_directories(dir_ + "/shard-00003-of-00004.h5");  // a directory, not a shard
  EXPECT_EQ(ListShards(dir_), (std::vector<std::string>{dir_ + "/shard-00000-of-00004.h5",
                                                        dir_ + "/shard-00002-of-00004.h5"}));
  EXPECT_THAT(InputErrorOf([&] { ListShards(dir_ + "/missing"); }),
              HasSubstr(dir_ + "/missing: directory = (missing)"));
}

/// A python3 that can import h5py: $STOWSIM_PYTHON, python3 on PATH, or the
/// Debian interpreter that python3-h5py installs into. "" if none can.
std::string PythonWithH5py() {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("STOWSIM_PYTHON")) candidates.push_back(env);
  candidates.push_back("python3");
  candidates.push_back("/usr/bin/python3");
  for (const std::string& python : candidates) {
    if (std::system((python + " -c 'import h5py, numpy' >/dev/null 2>&1").c_str()) == 0)
      return python;
  }
  return "";
}

TEST_F(DatasetTest, H5pyReadsTheShard) {
  const std::string python = PythonWithH5py();
  if (python.empty()) GTEST_SKIP() << "no python3 can import h5py (scripts/setup.sh installs it)";
  const std::string path = WriteTestShard();
  const std::string command =
      python + " " + STOWSIM_SOURCE_ROOT + "/tests/io/read_shard.py " + path;
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  char buffer[4096];
  while (size_t n = fread(buffer, 1, sizeof(buffer), pipe)) output.append(buffer, n);
  ASSERT_EQ(pclose(pipe), 0) << command << "\n" << output;
  const nlohmann::json j = nlohmann::json::parse(output);

  EXPECT_EQ(j.at("format"), "stowsim-shard");
  EXPECT_EQ(j.at("stowsim_schema_version"), kDatasetSchemaVersion);
  EXPECT_EQ(j.at("data_version"), kDataVersion);
  EXPECT_EQ(j.at("episode_count"), episodes().size());
  ASSERT_EQ(j.at("episodes").size(), episodes().size());
  for (size_t i = 0; i < episodes().size(); ++i) {
    SCOPED_TRACE("episode " + std::to_string(i));
    const Episode& e = episodes()[i];
    const nlohmann::json& p = j.at("episodes").at(i);
    EXPECT_EQ(p.at("index"), e.index);
    EXPECT_EQ(p.at("seed"), e.seed);
    EXPECT_EQ(p.at("content_hash"), e.content_hash);
    EXPECT_EQ(p.at("rgb_shape"), (std::vector<int>{e.rgb.rows, e.rgb.cols, 3}));
    EXPECT_EQ(p.at("depth_shape"), (std::vector<int>{e.depth.rows, e.depth.cols}));
    EXPECT_EQ(p.at("mask_shape"), (std::vector<int>{e.mask.rows, e.mask.cols}));
    // h5py sees RGB: its channel sums are ours (BGR) reversed.
    const cv::Scalar sum = cv::sum(e.rgb);
    EXPECT_EQ(p.at("rgb_channel_sums"), (std::vector<double>{sum[2], sum[1], sum[0]}));
    EXPECT_EQ(p.at("strategy"), static_cast<int>(e.strategy));
    EXPECT_EQ(p.at("items"), e.scene.items.size());
    const std::array<double, 7> critical = PoseToArray(e.critical().placement.X_BP);
    for (int k = 0; k < 7; ++k) EXPECT_EQ(p.at("critical_pose")[k].get<double>(), critical[k]);
    const nlohmann::json& row = p.at("first_affordance");
    const Affordance& a = e.affordances[0];
    EXPECT_EQ(row.at("strategy"), static_cast<int>(a.strategy));
    EXPECT_EQ(row.at("y"), a.y);
    EXPECT_EQ(row.at("z"), a.z);
    EXPECT_EQ(row.at("roll"), a.roll);
    EXPECT_EQ(row.at("extension"), a.extension);
    EXPECT_EQ(row.at("extension_min"), a.extension_min);
    EXPECT_EQ(row.at("extension_max"), a.extension_max);
    EXPECT_EQ(row.at("cost"), a.cost);
    EXPECT_EQ(row.at("mode"), a.mode);
    EXPECT_EQ(p.at("valid_affordances"), e.affordances.size());  // all costs < 1
  }
}

}  // namespace
}  // namespace stowsim::io
