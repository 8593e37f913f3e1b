// The teacher cache of `stowsim distill` (io/teacher_cache.h): what is
// written is read back exactly, and a file that is not a complete cache is
// refused with one line naming the file and the field.

#include "io/teacher_cache.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "core/voxel_grid.h"
#include "io/predictions.h"
#include "tests/testing/input_error.h"

namespace stowsim::io {
namespace {

namespace fs = std::filesystem;
using testing::InputErrorOf;

TeacherCache TwoEpisodes() {
  TeacherCache c;
  c.teacher = "VulcanVoxel-UNet3D/v1 xxh3-64=0123456789abcdef";
  c.episodes = {4, 17};
  c.content_hashes = {"aaaa", "bbbb"};
  c.occupancy.resize(2 * kVoxelCount);
  for (size_t i = 0; i < c.occupancy.size(); ++i) c.occupancy[i] = static_cast<uint8_t>(i * 7);
  return c;
}

std::string TempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("stowsim_teacher_cache_" + name)).string();
}

TEST(TeacherCacheTest, RoundTripsExactly) {
  const std::string path = TempPath("roundtrip.h5");
  const TeacherCache written = TwoEpisodes();
  WriteTeacherCache(path, written);
  const TeacherCache read = ReadTeacherCache(path);
  EXPECT_EQ(read.teacher, written.teacher);
  EXPECT_EQ(read.episodes, written.episodes);
  EXPECT_EQ(read.content_hashes, written.content_hashes);
  EXPECT_EQ(read.occupancy, written.occupancy);
  fs::remove(path);
}

TEST(TeacherCacheTest, RefusesToWriteSizesThatDisagree) {
  TeacherCache c = TwoEpisodes();
  c.content_hashes.pop_back();
  const std::string path = TempPath("disagree.h5");
  EXPECT_THROW(WriteTeacherCache(path, c), std::invalid_argument);
  EXPECT_FALSE(fs::exists(path));
}

TEST(TeacherCacheTest, RefusesAFileThatIsNotACache) {
  const std::string text = TempPath("text.h5");
  std::ofstream(text) << "not hdf5";
  const std::string refused = InputErrorOf([&] { ReadTeacherCache(text); });
  EXPECT_EQ(refused.rfind(text + ": ", 0), 0u) << refused;
  EXPECT_NE(refused.find("must be a complete stowsim teacher cache (HDF5)"), std::string::npos)
      << refused;
  fs::remove(text);

  // Another stowsim HDF5 file (a prediction file) has another format.
  const std::string other = TempPath("predictions.h5");
  PredictionFile p;
  p.method = "m";
  p.k = 1;
  WritePredictions(other, p);
  const std::string message = InputErrorOf([&] { ReadTeacherCache(other); });
  EXPECT_EQ(message.rfind(other + ": format = \"", 0), 0u) << message;
  EXPECT_NE(message.find(", must be \"stowsim-teacher-cache\""), std::string::npos) << message;
  fs::remove(other);
}

}  // namespace
}  // namespace stowsim::io
