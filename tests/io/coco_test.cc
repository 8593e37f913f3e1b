// The COCO export (io/coco.h): the RLE encoder against fixtures worked
// out by hand from pycocotools' published algorithm (maskApi.c rleEncode and
// rleToString), the fixed category table, and an exported small dataset whose
// masks, decoded by this file's own RLE decoder, equal the shards' instance
// masks pixel for pixel, written byte-identically on every run.
#include "io/coco.h"

#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/errors.h"
#include "core/pod_geometry.h"
#include "io/dataset.h"
#include "tests/testing/cached_dataset.h"

namespace stowsim::io {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The test's own decoder of a compressed COCO RLE string, the inverse of
/// rleToString as maskApi.c's rleFrString describes it: 5-bit groups, least
/// significant first, bit 5 (0x20) set while more groups follow, bit 4 of the
/// last group the sign; from the fourth count on, the count two before is added.
std::vector<uint32_t> DecodeCounts(const std::string& s) {
  std::vector<uint32_t> counts;
  size_t p = 0;
  while (p < s.size()) {
    int64_t x = 0;
    int shift = 0;
    bool more = true;
    while (more) {
      const int c = s.at(p++) - 48;
      EXPECT_GE(c, 0);
      EXPECT_LT(c, 64);
      x |= static_cast<int64_t>(c & 0x1f) << shift;
      shift += 5;
      more = (c & 0x20) != 0;
      if (!more && (c & 0x10) != 0) x -= int64_t{1} << shift;  // sign-extend
    }
    if (counts.size() > 2) x += counts[counts.size() - 2];
    EXPECT_GE(x, 0) << "negative run in " << s;
    counts.push_back(static_cast<uint32_t>(x));
  }
  return counts;
}

/// Counts (first run: background) to a rows x cols mask of 0/1, column-major.
cv::Mat DecodeMask(const std::vector<uint32_t>& counts, int rows, int cols) {
  cv::Mat mask(rows, cols, CV_8UC1, cv::Scalar(0));
  int64_t pos = 0;
  uint8_t value = 0;
  for (uint32_t run : counts) {
    for (uint32_t i = 0; i < run; ++i, ++pos) {
      if (pos >= int64_t{rows} * cols) {
        ADD_FAILURE() << "runs overflow the " << rows << " x " << cols << " image";
        return mask;
      }
      mask.at<uint8_t>(static_cast<int>(pos % rows), static_cast<int>(pos / rows)) = value;
    }
    value = 1 - value;
  }
  EXPECT_EQ(pos, int64_t{rows} * cols) << "runs do not cover the image";
  return mask;
}

TEST(CocoRleTest, ThreeByFourMaskGivesTheHandComputedString) {
  // 3 rows x 4 columns, the foreground value 10:
  //   row 0:  10  0 10 10
  //   row 1:  10  0  0 10
  //   row 2:   0 10  0 10
  // Column-major (Fortran) order reads the columns top to bottom, left to right:
  //   col 0: 1 1 0 | col 1: 0 0 1 | col 2: 1 0 0 | col 3: 1 1 1
  //   = 1 1 0 0 0 1 1 0 0 1 1 1
  // Runs, starting with the background: 0 zeros, 2 ones, 3 zeros, 2 ones,
  // 2 zeros, 3 ones -> counts [0, 2, 3, 2, 2, 3].
  // rleToString: x = counts[i], minus counts[i-2] for i > 2; then 5-bit groups
  // (c = x & 31, x >>= 5 arithmetic, more = (c & 16) ? x != -1 : x != 0,
  // c |= 32 when more), each written as the character 48 + c:
  //   i=0: x = 0           -> c = 0,  x = 0, no more  -> '0' (48)
  //   i=1: x = 2           -> c = 2                    -> '2' (50)
  //   i=2: x = 3           -> c = 3                    -> '3' (51)
  //   i=3: x = 2 - 2 = 0   -> c = 0                    -> '0' (48)
  //   i=4: x = 2 - 3 = -1  -> c = 31, x = -1, c & 16 and x == -1: no more
  //                                                    -> 'O' (48 + 31 = 79)
  //   i=5: x = 3 - 2 = 1   -> c = 1                    -> '1' (49)
  // String: "0230O1".
  const cv::Mat mask = (cv::Mat_<uint8_t>(3, 4) << 10, 0, 10, 10,  //
                        10, 0, 0, 10,                              //
                        0, 10, 0, 10);
  const std::vector<uint32_t> counts = CocoRunLengths(mask, 10);
  EXPECT_THAT(counts, ElementsAre(0, 2, 3, 2, 2, 3));
  EXPECT_EQ(CocoRleString(counts), "0230O1");
  EXPECT_EQ(DecodeCounts("0230O1"), counts);
}

TEST(CocoRleTest, LargeAndNegativeDeltasTakeSeveralCharacters) {
  // counts [5, 40, 1, 100, 3, 2]:
  //   i=0: 5                      -> '5' (53)
  //   i=1: 40 = 0b01_01000: c = 8, x = 1, more -> c = 8 | 32 = 40 -> 'X' (88);
  //        c = 1, x = 0, no more                                   -> '1' (49)
  //   i=2: 1                      -> '1'
  //   i=3: 100 - 40 = 60 = 0b01_11100: c = 28, x = 1; c & 16, x != -1: more
  //        -> c = 28 | 32 = 60 -> 'l' (108); c = 1, x = 0, no more -> '1'
  //   i=4: 3 - 1 = 2              -> '2' (50)
  //   i=5: 2 - 100 = -98: c = -98 & 31 = 30, x = -98 >> 5 = -4; c & 16,
  //        x != -1: more -> c = 30 | 32 = 62 -> 'n' (110);
  //        c = -4 & 31 = 28, x = -1; c & 16 and x == -1: no more -> 'L' (76)
  // String: "5X11l12nL".
  const std::vector<uint32_t> counts = {5, 40, 1, 100, 3, 2};
  EXPECT_EQ(CocoRleString(counts), "5X11l12nL");
  EXPECT_EQ(DecodeCounts("5X11l12nL"), counts);
}

TEST(CocoRleTest, EmptyAndFullMasks) {
  const cv::Mat none(3, 4, CV_8UC1, cv::Scalar(0));
  EXPECT_THAT(CocoRunLengths(none, 10), ElementsAre(12));
  EXPECT_EQ(CocoRleString({12}), "<");  // 48 + 12
  const cv::Mat all(3, 4, CV_8UC1, cv::Scalar(10));
  EXPECT_THAT(CocoRunLengths(all, 10), ElementsAre(0, 12));
  EXPECT_EQ(CocoRleString({0, 12}), "0<");
}

TEST(CocoCategoryTest, TheShapeIsTheMeshFileWhateverTheFamilyIsCalled) {
  EXPECT_EQ(CocoCategoryId("assets/items/box.obj"), 1);
  EXPECT_EQ(CocoCategoryId("/opt/stowsim/assets/items/box.obj"), 1);
  EXPECT_EQ(CocoCategoryId("assets/items/hex_prism.obj"), 8);
  EXPECT_EQ(CocoCategoryId("assets/items/dome.obj"), 10);
  EXPECT_EQ(CocoCategoryId("my_meshes/teapot.stl"), kCocoOtherCategoryId);
  std::set<int> ids;
  std::set<std::string> names;
  for (const CocoCategory& c : CocoCategories()) {
    ids.insert(c.id);
    names.insert(c.name);
  }
  EXPECT_EQ(ids.size(), CocoCategories().size());
  EXPECT_EQ(names.size(), CocoCategories().size());
  EXPECT_EQ(ids.count(kCocoOtherCategoryId), 1u);
}

Episode SyntheticEpisode() {
  Episode ep;
  ep.index = 3;
  ep.scene.items.resize(3);
  ep.scene.items[0].mesh_path = "assets/items/book.obj";
  ep.scene.items[1].mesh_path = "assets/items/box.obj";
  ep.scene.items[2].mesh_path = "assets/items/rock.obj";
  // Item 1 at rows 1-2, columns 2-4 (5 pixels); item 0 hidden; walls and lip around.
  ep.mask = (cv::Mat_<uint8_t>(4, 6) << 0, 1, 1, 1, 1, 0,  //
             5, 5, 11, 11, 5, 5,                           //
             5, 6, 11, 11, 11, 5,                          //
             6, 6, 6, 12, 6, 6);
  return ep;
}

TEST(CocoAnnotationTest, VisibleItemsOnlyWithBboxAreaAndCategory) {
  const std::vector<CocoAnnotation> a = CocoItemAnnotations(SyntheticEpisode(), "x.h5");
  ASSERT_EQ(a.size(), 2u) << "item 0 has no pixel";
  EXPECT_EQ(a[0].item, 1);
  EXPECT_EQ(a[0].category_id, 1);  // box
  EXPECT_THAT(a[0].bbox, ElementsAre(2, 1, 3, 2));
  EXPECT_EQ(a[0].area, 5);
  EXPECT_EQ(a[1].item, 2);
  EXPECT_EQ(a[1].category_id, 9);  // rock
  EXPECT_THAT(a[1].bbox, ElementsAre(3, 3, 1, 1));
  EXPECT_EQ(a[1].area, 1);
}

TEST(CocoAnnotationTest, MaskIdOfNoItemIsRefusedNamingTheEpisode) {
  Episode ep = SyntheticEpisode();
  ep.mask.at<uint8_t>(0, 0) = 13;  // item 3 of 3
  try {
    CocoItemAnnotations(ep, "x.h5");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "x.h5: episodes/00000003/mask = 13, an item id (10 + k) must name one of the "
                 "scene's 3 items");
  }
}

/// A small dataset of the default family in two shards (2 + 1 episodes).
std::string Dataset() {
  generator::GenerateOptions o = testing::FamilyOptions("default", 3, 7);
  o.shard_count = 2;
  o.replay = false;
  o.perceive = false;
  return testing::CachedDataset("coco_default", o);
}

/// A fresh directory of this test process.
std::string OutDir(const std::string& name) {
  const std::string dir =
      ::testing::TempDir() + "/coco_test_" + std::to_string(::getpid()) + "_" + name;
  fs::remove_all(dir);
  return dir;
}

TEST(CocoExportTest, DecodedMasksEqualTheShardsInstanceMasks) {
  const std::string data = Dataset();
  CocoExportOptions o;
  o.data_dir = data;
  o.out_dir = OutDir("decode");
  o.command = "test";
  const CocoExportSummary summary = ExportCoco(o);
  EXPECT_EQ(summary.json_path, o.out_dir + "/instances.json");
  const nlohmann::json j = nlohmann::json::parse(ReadBytes(summary.json_path));
  ASSERT_EQ(j.at("images").size(), 3u);
  EXPECT_EQ(summary.images, 3u);
  EXPECT_EQ(summary.annotations, j.at("annotations").size());
  EXPECT_EQ(j.at("info").at("stowsim_data_version"), kDataVersion);
  EXPECT_EQ(j.at("info").at("command"), "test");
  EXPECT_EQ(j.at("categories").size(), CocoCategories().size());

  // The episodes as stored, by image id (images are numbered in shard order).
  std::map<int, Episode> by_image;
  int next_id = 1;
  for (const std::string& shard : ListShards(data)) {
    for (Episode& ep : ReadShard(shard)) by_image.emplace(next_id++, std::move(ep));
  }
  ASSERT_EQ(by_image.size(), 3u);
  for (const auto& image : j.at("images")) {
    const Episode& ep = by_image.at(image.at("id").get<int>());
    EXPECT_EQ(image.at("episode").get<uint64_t>(), ep.index);
    EXPECT_EQ(image.at("seed").get<uint64_t>(), ep.seed);
    EXPECT_EQ(image.at("width").get<int>(), ep.rgb.cols);
    EXPECT_EQ(image.at("height").get<int>(), ep.rgb.rows);
    const cv::Mat png = cv::imread(o.out_dir + "/" + image.at("file_name").get<std::string>(),
                                   cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(png.empty()) << image.at("file_name");
    EXPECT_EQ(cv::norm(png, ep.rgb, cv::NORM_INF), 0) << "the PNG is the stored RGB view";
  }
  EXPECT_EQ(j.at("images")[0].at("file_name"), "images/shard-00000-of-00002-00000000.png");
  EXPECT_EQ(j.at("images")[2].at("file_name"), "images/shard-00001-of-00002-00000002.png");

  std::map<int, std::set<int>> annotated;  // image id -> items
  int expected_id = 1;
  for (const auto& a : j.at("annotations")) {
    EXPECT_EQ(a.at("id").get<int>(), expected_id++);
    const int image_id = a.at("image_id").get<int>();
    const Episode& ep = by_image.at(image_id);
    const int item = a.at("item").get<int>();
    ASSERT_GE(item, 0);
    ASSERT_LT(item, static_cast<int>(ep.scene.items.size()));
    EXPECT_TRUE(annotated[image_id].insert(item).second) << "one annotation per item";
    EXPECT_EQ(a.at("category_id").get<int>(), CocoCategoryId(ep.scene.items[item].mesh_path));
    EXPECT_EQ(a.at("family"), ep.scene.items[item].family);
    EXPECT_EQ(a.at("iscrowd"), 0);
    const auto& seg = a.at("segmentation");
    EXPECT_EQ(seg.at("size")[0].get<int>(), ep.mask.rows);
    EXPECT_EQ(seg.at("size")[1].get<int>(), ep.mask.cols);

    const cv::Mat decoded =
        DecodeMask(DecodeCounts(seg.at("counts").get<std::string>()), ep.mask.rows, ep.mask.cols);
    cv::Mat truth;
    cv::compare(ep.mask, kFirstItemId + item, truth, cv::CMP_EQ);
    truth /= 255;
    EXPECT_EQ(cv::countNonZero(decoded != truth), 0)
        << "image " << image_id << " item " << item << " differs from the shard's mask";
    int x0 = ep.mask.cols, y0 = ep.mask.rows, x1 = -1, y1 = -1;
    for (int r = 0; r < truth.rows; ++r) {
      for (int c = 0; c < truth.cols; ++c) {
        if (truth.at<uint8_t>(r, c) == 0) continue;
        x0 = std::min(x0, c);
        x1 = std::max(x1, c);
        y0 = std::min(y0, r);
        y1 = std::max(y1, r);
      }
    }
    EXPECT_EQ(a.at("bbox"), nlohmann::json({x0, y0, x1 - x0 + 1, y1 - y0 + 1}));
    EXPECT_EQ(a.at("area").get<int>(), cv::countNonZero(truth));
  }
  // Every item with a pixel in the mask has its annotation.
  for (const auto& [image_id, ep] : by_image) {
    std::set<int> visible;
    for (int r = 0; r < ep.mask.rows; ++r) {
      for (int c = 0; c < ep.mask.cols; ++c) {
        const int id = ep.mask.at<uint8_t>(r, c);
        if (id >= kFirstItemId) visible.insert(id - kFirstItemId);
      }
    }
    EXPECT_FALSE(visible.empty());
    EXPECT_EQ(annotated[image_id], visible) << "image " << image_id;
  }
}

TEST(CocoExportTest, TwoExportsAreByteIdentical) {
  const std::string data = Dataset();
  CocoExportOptions o;
  o.data_dir = data;
  o.command = "stowsim export-coco";
  o.out_dir = OutDir("a");
  ExportCoco(o);
  const std::string a = o.out_dir;
  o.out_dir = OutDir("b");
  ExportCoco(o);
  ExportCoco(o);  // a rerun over its own output
  const std::string b = o.out_dir;
  std::vector<std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(a)) {
    if (entry.is_regular_file()) files.push_back(fs::relative(entry.path(), a).string());
  }
  ASSERT_EQ(files.size(), 4u) << "instances.json and 3 images, no temporary left";
  for (const std::string& f : files) {
    const std::string bytes = ReadBytes(a + "/" + f);
    ASSERT_FALSE(bytes.empty()) << f;
    EXPECT_EQ(bytes, ReadBytes(b + "/" + f)) << f << " differs between two exports";
  }
}

TEST(CocoExportTest, RefusesAMissingDirectoryAndOneWithoutShards) {
  CocoExportOptions o;
  o.out_dir = OutDir("refused");
  o.data_dir = OutDir("missing");
  try {
    ExportCoco(o);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              o.data_dir + ": directory = (missing), must be a dataset directory");
  }
  o.data_dir = OutDir("empty");
  fs::create_directories(o.data_dir);
  std::ofstream(o.data_dir + "/notes.txt") << "not a shard\n";
  try {
    ExportCoco(o);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              o.data_dir + ": shards = (none), must hold at least one complete shard-*-of-*.h5");
  }
  EXPECT_FALSE(fs::exists(o.out_dir)) << "nothing is written for refused input";
}

}  // namespace
}  // namespace stowsim::io
