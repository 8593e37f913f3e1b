// Inputs that claim huge sizes (docs/reliability.md): a shard claiming 10^9
// episodes, a mesh claiming 10^7 triangles, a scene family asking for 10^5
// items, a prediction file with k = 10^6. Each is refused by name, with the
// limit, before anything of that size is allocated: the process's peak RSS
// does not grow by more than 64 MB while it is read.
#include <sys/resource.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/blade.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "generator/generate.h"
#include "io/dataset.h"
#include "io/mesh/mesh_io.h"
#include "io/predictions.h"
#include "sim/scene_config.h"
#include "tests/testing/cached_dataset.h"
#include "tests/testing/data_version.h"
#include "tests/testing/input_error.h"

namespace stowsim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::InputErrorOf;

/// The process's peak resident set so far, in MB.
double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

/// The InputError of `read`, checking that the peak RSS grew by at most 64 MB.
template <typename F>
std::string RefusedInBoundedMemory(F&& read) {
  const double before = PeakRssMb();
  const std::string error = InputErrorOf(read);
  EXPECT_LE(PeakRssMb() - before, 64.0) << "peak RSS grew while refusing: " << error;
  return error;
}

class HugeClaimsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "/huge_claims_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  std::string dir_;
};

TEST_F(HugeClaimsTest, AShardClaimingABillionEpisodesIsRefusedByItsCount) {
  const generator::GenerateOptions o = testing::BareFamilyOptions("sparse", 1, 5, dir_ + "/data");
  generator::RunGenerate(o);
  const std::string shard = o.out_dir + "/" + io::ShardFileName(0, 1);
  testing::SetRootIntAttribute(shard, "episode_count", 1000000000);
  const std::string want = shard + ": episode_count = 1000000000, but the file holds 1 episodes";
  EXPECT_EQ(RefusedInBoundedMemory([&] { io::ReadShardSummary(shard); }), want);
  EXPECT_EQ(RefusedInBoundedMemory([&] { io::ReadShard(shard); }), want);
  EXPECT_EQ(RefusedInBoundedMemory([&] { io::OpenDatasets({o.out_dir}); }), want);
}

TEST_F(HugeClaimsTest, ABinaryStlClaimingTenMillionFacetsIsRefusedBeforeAssimp) {
  const std::string path = dir_ + "/claims.stl";
  std::string bytes(84 + 50, '\0');  // a header, the count and one facet
  const uint32_t facets = 10000000;
  for (int i = 0; i < 4; ++i) bytes[80 + i] = static_cast<char>((facets >> (8 * i)) & 0xff);
  std::ofstream(path, std::ios::binary) << bytes;
  EXPECT_EQ(RefusedInBoundedMemory([&] { io::LoadMesh(path); }),
            path +
                ": facet count = 10000000, a binary STL of that many facets holds 500000084 "
                "bytes, the file 134");
}

TEST_F(HugeClaimsTest, APlyClaimingTenMillionFacesIsRefusedBeforeAssimp) {
  for (const char* format : {"ascii", "binary_little_endian"}) {
    const std::string path = dir_ + "/claims_" + format + ".ply";
    std::ofstream(path, std::ios::binary)
        << "ply\nformat " << format
        << " 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
           "element face 10000000\nproperty list uchar int vertex_indices\nend_header\n"
           "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    const std::string error = RefusedInBoundedMemory([&] { io::LoadMesh(path); });
    EXPECT_EQ(error, path + ": element face = 10000000, more elements than the file's " +
                         std::to_string(fs::file_size(path)) + " bytes can hold")
        << format;
  }
}

TEST_F(HugeClaimsTest, AMeshThatFitsItsClaimsStillLoads) {
  // The checks refuse claims, not meshes: a binary STL and an ASCII PLY that
  // hold what they claim load.
  const std::string stl = dir_ + "/one.stl";
  std::string bytes(84 + 50, '\0');
  bytes[80] = 1;
  const float corners[9] = {0, 0, 0, 0.1f, 0, 0, 0, 0.1f, 0};
  std::memcpy(bytes.data() + 84 + 12, corners, sizeof corners);
  std::ofstream(stl, std::ios::binary) << bytes;
  EXPECT_EQ(io::LoadMesh(stl).triangles.size(), 1u);
  const std::string ply = dir_ + "/one.ply";
  std::ofstream(ply, std::ios::binary)
      << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
         "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
         "0 0 0\n0.1 0 0\n0 0.1 0\n3 0 1 2\n";
  EXPECT_EQ(io::LoadMesh(ply).triangles.size(), 1u);
}

TEST_F(HugeClaimsTest, ASceneFamilyAskingForAHundredThousandItemsIsRefusedByTheLimit) {
  std::ifstream in(std::string(STOWSIM_SOURCE_ROOT) + "/scenes/default.yaml");
  std::string yaml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = yaml.find("count: [");
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, yaml.find(']', at) + 1 - at, "count: [100000, 100000]");
  const std::string path = dir_ + "/huge.yaml";
  std::ofstream(path) << yaml;
  EXPECT_THAT(RefusedInBoundedMemory([&] { sim::LoadSceneConfig(path); }),
              HasSubstr(path + ": items.count = [100000, 100000], must lie within [1, 60]"));
}

TEST_F(HugeClaimsTest, APredictionFileClaimingAMillionPlacementsIsRefusedByTheLimit) {
  io::PredictionFile file;
  file.method = "huge claims";
  file.k = 1;
  file.candidates = 0;
  io::EpisodePrediction p;
  p.episode = 0;
  p.top_k = {{StraightPlacement(0.0, 0.0, 0.05, 0.0, 0.1), 1.0}};
  file.episodes.push_back(p);
  const std::string path = dir_ + "/pred.h5";
  io::WritePredictions(path, file);
  testing::SetRootIntAttribute(path, "k", 1000000);
  EXPECT_EQ(RefusedInBoundedMemory([&] { io::ReadPredictions(path); }),
            path + ": k = 1000000, must be in [1, " + std::to_string(io::kMaxPredictionK) + "]");
  testing::SetRootIntAttribute(path, "k", 1);
  testing::SetRootIntAttribute(path, "candidates", 1000000000);
  EXPECT_EQ(RefusedInBoundedMemory([&] { io::ReadPredictions(path); }),
            path + ": candidates = 1000000000, must be in [0, " +
                std::to_string(io::kMaxPredictionCandidates) + "]");
}

}  // namespace
}  // namespace stowsim
