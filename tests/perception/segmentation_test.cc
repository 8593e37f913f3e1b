// User-supplied masks and the mask-noise model.
//
// Invariants of ApplyMaskNoise checked here on rendered masks: the output is a
// function of (mask, noise, seed); boundary noise changes only pixels within
// boundary_px of an object boundary, and only pixels that hold an object id
// before or after; merges reduce and splits increase the number of object ids;
// walls, lip and background are never merged, split or relabelled among
// themselves. The seed can be replayed with STOWSIM_TEST_SEED.
#include "perception/segmentation.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "core/pod_geometry.h"
#include "sim/scene.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"

namespace stowsim::perception {
namespace {

using ::testing::HasSubstr;

uint64_t TestSeed() {
  const char* text = std::getenv("STOWSIM_TEST_SEED");
  return text != nullptr ? std::strtoull(text, nullptr, 10) : 7;
}

/// The rendered instance mask of a generated scene, cached per (family, seed).
const cv::Mat& RenderedMask(const std::string& family, uint64_t seed) {
  static std::map<std::pair<std::string, uint64_t>, cv::Mat> cache;
  cv::Mat& mask = cache[{family, seed}];
  if (mask.empty()) {
    const sim::SceneConfig config =
        sim::LoadSceneConfig(std::string(STOWSIM_SOURCE_ROOT) + "/scenes/" + family + ".yaml");
    const sim::Scene scene = sim::GenerateScene(config, seed);
    sim::Renderer renderer(scene.intrinsics.width, scene.intrinsics.height);
    mask = sim::RenderScene(scene, &renderer, config.depth_noise, /*noisy=*/false).mask;
  }
  return mask;
}

std::set<int> ObjectIds(const cv::Mat& mask) {
  std::set<int> ids;
  for (auto it = mask.begin<uint8_t>(); it != mask.end<uint8_t>(); ++it) {
    if (*it >= kFirstItemId) ids.insert(*it);
  }
  return ids;
}

bool IsObject(int id) { return id >= kFirstItemId; }

/// Euclidean distance (px) from each pixel to the nearest object boundary: a
/// pixel of an object with a 4-neighbour of another id, or a pixel next to an object.
cv::Mat DistanceToObjectBoundary(const cv::Mat& mask) {
  cv::Mat not_boundary(mask.size(), CV_8U, cv::Scalar(1));
  for (int v = 0; v < mask.rows; ++v) {
    for (int u = 0; u < mask.cols; ++u) {
      const int a = mask.at<uint8_t>(v, u);
      const int du[] = {1, -1, 0, 0}, dv[] = {0, 0, 1, -1};
      for (int k = 0; k < 4; ++k) {
        const int uu = u + du[k], vv = v + dv[k];
        if (uu < 0 || vv < 0 || uu >= mask.cols || vv >= mask.rows) continue;
        const int b = mask.at<uint8_t>(vv, uu);
        if (a != b && (IsObject(a) || IsObject(b))) not_boundary.at<uint8_t>(v, u) = 0;
      }
    }
  }
  cv::Mat dist;
  cv::distanceTransform(not_boundary, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  return dist;
}

TEST(ApplyMaskNoiseTest, IsDeterministicPerSeed) {
  const cv::Mat& mask = RenderedMask("default", 3);
  MaskNoise noise;
  noise.boundary_px = 3;
  noise.merge_probability = 0.4;
  noise.split_probability = 0.4;
  const uint64_t seed = TestSeed();
  const cv::Mat a = ApplyMaskNoise(mask, noise, seed);
  const cv::Mat b = ApplyMaskNoise(mask, noise, seed);
  EXPECT_EQ(cv::countNonZero(a != b), 0);
  EXPECT_GT(cv::countNonZero(a != mask), 0);
  // Another seed gives another perturbation.
  EXPECT_GT(cv::countNonZero(ApplyMaskNoise(mask, noise, seed + 1) != a), 0);
}

TEST(ApplyMaskNoiseTest, ZeroNoiseReturnsTheMaskUnchanged) {
  const cv::Mat& mask = RenderedMask("default", 3);
  const cv::Mat out = ApplyMaskNoise(mask, MaskNoise{}, TestSeed());
  EXPECT_EQ(cv::countNonZero(out != mask), 0);
  EXPECT_NE(out.data, mask.data) << "a copy, not a view";
}

TEST(ApplyMaskNoiseTest, BoundaryNoiseChangesOnlyPixelsNearObjectBoundaries) {
  for (const std::string family : {"default", "high_clutter"}) {
    const cv::Mat& mask = RenderedMask(family, 3);
    const cv::Mat dist = DistanceToObjectBoundary(mask);
    for (const int px : {1, 3, 6}) {
      MaskNoise noise;
      noise.boundary_px = px;
      const cv::Mat out = ApplyMaskNoise(mask, noise, TestSeed());
      int changed = 0;
      for (int v = 0; v < mask.rows; ++v) {
        for (int u = 0; u < mask.cols; ++u) {
          const int before = mask.at<uint8_t>(v, u), after = out.at<uint8_t>(v, u);
          if (before == after) continue;
          ++changed;
          ASSERT_LE(dist.at<float>(v, u), px + 1e-3f)
              << family << ": pixel (" << u << ", " << v << ") changed " << before << " -> "
              << after << " with boundary_px = " << px;
          ASSERT_TRUE(IsObject(before) || IsObject(after))
              << "a pixel changed from " << before << " to " << after << " without an object";
        }
      }
      EXPECT_GT(changed, 0) << family << " boundary_px = " << px;
      // Boundary noise alone neither adds nor removes ids (a thin object may vanish when eroded).
      const std::set<int> before = ObjectIds(mask), after = ObjectIds(out);
      EXPECT_TRUE(std::includes(before.begin(), before.end(), after.begin(), after.end()));
    }
  }
}

TEST(ApplyMaskNoiseTest, ErodesAndDilatesBothHappen) {
  const cv::Mat& mask = RenderedMask("default", 3);
  MaskNoise noise;
  noise.boundary_px = 2;
  int grew = 0, shrank = 0;
  for (uint64_t seed = 0; seed < 8; ++seed) {
    const cv::Mat out = ApplyMaskNoise(mask, noise, seed);
    for (const int id : ObjectIds(mask)) {
      const int a = cv::countNonZero(mask == id), b = cv::countNonZero(out == id);
      grew += b > a;
      shrank += b < a;
    }
  }
  EXPECT_GT(grew, 0);
  EXPECT_GT(shrank, 0);
}

TEST(ApplyMaskNoiseTest, MergingReducesTheNumberOfObjects) {
  const cv::Mat& mask = RenderedMask("high_clutter", 3);
  const std::set<int> before = ObjectIds(mask);
  ASSERT_GE(before.size(), 3u);
  MaskNoise noise;
  noise.merge_probability = 1.0;
  const cv::Mat out = ApplyMaskNoise(mask, noise, TestSeed());
  const std::set<int> after = ObjectIds(out);
  EXPECT_LT(after.size(), before.size());
  // A merge only relabels object pixels with another existing object id.
  EXPECT_TRUE(std::includes(before.begin(), before.end(), after.begin(), after.end()));
  const cv::Mat changed = out != mask;
  EXPECT_EQ(cv::countNonZero(changed & (mask < kFirstItemId)), 0);
  EXPECT_EQ(cv::countNonZero(changed & (out < kFirstItemId)), 0);
}

TEST(ApplyMaskNoiseTest, SplittingIncreasesTheNumberOfObjects) {
  const cv::Mat& mask = RenderedMask("default", 3);
  const std::set<int> before = ObjectIds(mask);
  MaskNoise noise;
  noise.split_probability = 1.0;
  const cv::Mat out = ApplyMaskNoise(mask, noise, TestSeed());
  const std::set<int> after = ObjectIds(out);
  EXPECT_GT(after.size(), before.size());
  EXPECT_LE(after.size(), 2 * before.size());
  // Each object keeps its id on one part; the other part's id is new; only object pixels change.
  EXPECT_TRUE(std::includes(after.begin(), after.end(), before.begin(), before.end()));
  const cv::Mat changed = out != mask;
  EXPECT_EQ(cv::countNonZero(changed & (mask < kFirstItemId)), 0);
  // The object pixels as a whole stay where they were.
  EXPECT_EQ(cv::countNonZero((out >= kFirstItemId) != (mask >= kFirstItemId)), 0);
}

TEST(ApplyMaskNoiseTest, WallsLipAndBackgroundAreUntouchedAwayFromObjects) {
  const cv::Mat& mask = RenderedMask("deformed", 3);
  MaskNoise noise;
  noise.boundary_px = 4;
  noise.merge_probability = 0.5;
  noise.split_probability = 0.5;
  const cv::Mat out = ApplyMaskNoise(mask, noise, TestSeed());
  const cv::Mat dist = DistanceToObjectBoundary(mask);
  int non_object = 0;
  for (int v = 0; v < mask.rows; ++v) {
    for (int u = 0; u < mask.cols; ++u) {
      const int before = mask.at<uint8_t>(v, u);
      if (IsObject(before)) continue;
      ++non_object;
      if (dist.at<float>(v, u) > noise.boundary_px + 1e-3f) {
        ASSERT_EQ(out.at<uint8_t>(v, u), before) << "pixel (" << u << ", " << v << ")";
      } else if (out.at<uint8_t>(v, u) != before) {
        // Near an object a wall pixel may be claimed by a dilating object, never relabelled
        // as another wall, the lip or background.
        ASSERT_TRUE(IsObject(out.at<uint8_t>(v, u)));
      }
    }
  }
  EXPECT_GT(non_object, 0);
  // With merges and splits only, no non-object pixel changes at all.
  noise.boundary_px = 0;
  const cv::Mat topology_only = ApplyMaskNoise(mask, noise, TestSeed());
  EXPECT_EQ(cv::countNonZero((topology_only != mask) & (mask < kFirstItemId)), 0);
}

TEST(ApplyMaskNoiseTest, RefusesBadParameters) {
  MaskNoise noise;
  noise.boundary_px = -1;
  EXPECT_EQ(CheckMaskNoise(noise).Message(), "boundary_px = -1, must be in [0, 64]");
  noise = {};
  noise.merge_probability = 1.5;
  EXPECT_EQ(CheckMaskNoise(noise).Message(), "merge_probability = 1.5, must be in [0, 1]");
  noise = {};
  noise.split_probability = std::nan("");
  EXPECT_THAT(CheckMaskNoise(noise).Message(), HasSubstr("split_probability = nan"));
  EXPECT_TRUE(CheckMaskNoise(MaskNoise{}).ok());
  noise = {};
  noise.merge_probability = -0.1;
  EXPECT_THROW(ApplyMaskNoise(cv::Mat(4, 4, CV_8U, cv::Scalar(10)), noise, 1),
               std::invalid_argument);
  EXPECT_THROW(ApplyMaskNoise(cv::Mat(4, 4, CV_16U, cv::Scalar(10)), MaskNoise{}, 1),
               std::invalid_argument);
}

TEST(GuardWallBoundariesTest, ClearsWallLabelsNearObjectsOnly) {
  const cv::Mat& mask = RenderedMask("default", 3);
  const cv::Mat out = GuardWallBoundaries(mask, 3);
  cv::Mat not_object = mask < kFirstItemId;
  cv::Mat dist;
  cv::distanceTransform(not_object, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  int cleared = 0;
  for (int v = 0; v < mask.rows; ++v) {
    for (int u = 0; u < mask.cols; ++u) {
      const int before = mask.at<uint8_t>(v, u), after = out.at<uint8_t>(v, u);
      const bool wall = before >= 1 && before <= kNumWallFaces;
      if (wall && dist.at<float>(v, u) <= 3.0f) {
        ASSERT_EQ(after, kMaskBackground);
        ++cleared;
      } else {
        ASSERT_EQ(after, before);
      }
    }
  }
  EXPECT_GT(cleared, 100);
  EXPECT_EQ(cv::countNonZero(GuardWallBoundaries(mask, 0) != mask), 0);
  EXPECT_THROW(GuardWallBoundaries(mask, -1), std::invalid_argument);
}

// --- LoadMaskImage -------------------------------------------------------------------

std::string TempPath(const std::string& name) { return ::testing::TempDir() + "/" + name; }

std::string LoadError(const std::string& path, const CameraIntrinsics& k) {
  try {
    LoadMaskImage(path, k);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(LoadMaskImageTest, RoundTripsARenderedMask) {
  const cv::Mat& mask = RenderedMask("default", 3);
  const std::string path = TempPath("mask_ok.png");
  ASSERT_TRUE(cv::imwrite(path, mask));
  CameraIntrinsics k;
  k.width = mask.cols;
  k.height = mask.rows;
  const cv::Mat loaded = LoadMaskImage(path, k);
  ASSERT_EQ(loaded.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(loaded != mask), 0);
}

TEST(LoadMaskImageTest, RefusesAWrongSizeNamingTheFile) {
  const std::string path = TempPath("mask_small.png");
  ASSERT_TRUE(cv::imwrite(path, cv::Mat(240, 320, CV_8U, cv::Scalar(1))));
  EXPECT_EQ(LoadError(path, CameraIntrinsics{}),
            path + ": mask = 320x240, must match the intrinsics 640x480");
}

TEST(LoadMaskImageTest, RefusesAWrongTypeNamingTheFile) {
  CameraIntrinsics k;
  k.width = 8;
  k.height = 6;
  const std::string colour = TempPath("mask_colour.png");
  ASSERT_TRUE(cv::imwrite(colour, cv::Mat(6, 8, CV_8UC3, cv::Scalar(1, 2, 3))));
  EXPECT_EQ(LoadError(colour, k),
            colour + ": mask.type = CV_8UC3, must be CV_8UC1 (8-bit single-channel)");
  const std::string wide = TempPath("mask_16bit.png");
  ASSERT_TRUE(cv::imwrite(wide, cv::Mat(6, 8, CV_16U, cv::Scalar(1))));
  EXPECT_THAT(LoadError(wide, k), HasSubstr(wide + ": mask.type = CV_16UC1"));
}

TEST(LoadMaskImageTest, RefusesUnreadableFilesAndUnusedIds) {
  CameraIntrinsics k;
  k.width = 8;
  k.height = 6;
  const std::string missing = TempPath("no_such_mask.png");
  std::filesystem::remove(missing);
  EXPECT_THAT(LoadError(missing, k), HasSubstr(missing + ": mask = unreadable or not a PNG"));
  const std::string jpeg = TempPath("mask.jpg");
  ASSERT_TRUE(cv::imwrite(jpeg, cv::Mat(6, 8, CV_8U, cv::Scalar(1))));
  EXPECT_THAT(LoadError(jpeg, k), HasSubstr(jpeg + ": mask = unreadable or not a PNG"));
  const std::string odd = TempPath("mask_odd_id.png");
  cv::Mat m(6, 8, CV_8U, cv::Scalar(1));
  m.at<uint8_t>(2, 5) = 8;
  ASSERT_TRUE(cv::imwrite(odd, m));
  EXPECT_EQ(LoadError(odd, k), odd +
                                   ": mask(5, 2) = 8, must be 0 (background), 1..5 (walls), "
                                   "6 (lip) or >= 10 (objects)");
}

// --- SegmentByGeometry -----------------------------------------------------------

/// Agreement of the depth-only mask with the renderer's: per class (walls by
/// face, lip, objects as one class) the share of the renderer's pixels of that
/// class that the geometric mask gives the same class.
TEST(SegmentByGeometryTest, AgreesWithTheRenderedMaskOnWallsLipAndObjects) {
  for (const std::string family : {"default", "deformed", "high_clutter"}) {
    const sim::SceneConfig config =
        sim::LoadSceneConfig(std::string(STOWSIM_SOURCE_ROOT) + "/scenes/" + family + ".yaml");
    const sim::Scene scene = sim::GenerateScene(config, 3);
    sim::Renderer renderer(scene.intrinsics.width, scene.intrinsics.height);
    const sim::RenderOutput view =
        sim::RenderScene(scene, &renderer, config.depth_noise, /*noisy=*/true);
    const cv::Mat mask = SegmentByGeometry(view.depth, scene.intrinsics, scene.X_BC, scene.pod);
    const auto cls = [](int id) { return id >= kFirstItemId ? kFirstItemId : id; };
    std::map<int, std::pair<int, int>> agree;  // class -> (same, all)
    for (int v = 0; v < mask.rows; ++v) {
      for (int u = 0; u < mask.cols; ++u) {
        const int truth = cls(view.mask.at<uint8_t>(v, u));
        if (truth == kMaskBackground || !(view.depth.at<float>(v, u) > 0)) continue;
        auto& [same, all] = agree[truth];
        same += cls(mask.at<uint8_t>(v, u)) == truth;
        ++all;
      }
    }
    ASSERT_GT(agree[kFirstItemId].second, 1000) << family;
    for (const auto& [c, counts] : agree) {
      const double share = static_cast<double>(counts.first) / counts.second;
      // Items within the wall band of a wall read as that wall, and fabric
      // bulges beyond the band as items: most pixels still agree.
      EXPECT_GT(share, 0.80) << family << " class " << c << ": " << counts.first << " of "
                             << counts.second;
    }
    // Several objects, ids from 10 up without a gap.
    const std::set<int> ids = ObjectIds(mask);
    ASSERT_GE(ids.size(), 2u) << family;
    EXPECT_EQ(*ids.begin(), kFirstItemId);
    EXPECT_EQ(*ids.rbegin(), kFirstItemId + static_cast<int>(ids.size()) - 1);
  }
}

TEST(SegmentByGeometryTest, RefusesADepthOfAnotherSize) {
  CameraIntrinsics k;
  EXPECT_THROW(SegmentByGeometry(cv::Mat(10, 10, CV_32FC1, cv::Scalar(0.5)), k,
                                 Eigen::Isometry3d::Identity(), PodGeometry()),
               std::invalid_argument);
}

}  // namespace
}  // namespace stowsim::perception
