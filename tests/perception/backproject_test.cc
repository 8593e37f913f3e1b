// Back-projection of rendered views: points land on the true surfaces of the
// element their mask id names, normals face the camera, and malformed
// observations are refused with messages that name the field and the rule.
#include "perception/backproject.h"
#include "tests/perception/testing/rendered_scene.h"
#include "tests/testing/closest_point.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/errors.h"
#include "sim/scene.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"

namespace stowsim::perception {
namespace {

using stowsim::testing::ClosestOnTriangle;
using testing::MakeObservation;
using testing::Render;
using testing::RenderedScene;

using ::testing::HasSubstr;

double DistanceToMesh(const Eigen::Vector3d& p, const TriangleMesh& mesh) {
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d q =
        ClosestOnTriangle(p, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
    best = std::min(best, (p - q).squaredNorm());
  }
  return std::sqrt(best);
}

/// The true mesh of the element a mask id names, or nullptr.
const TriangleMesh* ElementMesh(const sim::Scene& scene, const std::vector<TriangleMesh>& items,
                                int id) {
  if (id >= 1 && id <= kNumWallFaces) return &scene.walls[id - 1];
  if (id == kMaskLip) return &scene.lip;
  if (id >= kFirstItemId && id - kFirstItemId < static_cast<int>(items.size())) {
    return &items[id - kFirstItemId];
  }
  return nullptr;
}

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1))];
}

class BackProjectSceneTest : public ::testing::TestWithParam<std::string> {};

TEST_P(BackProjectSceneTest, NoiseFreePointsLieOnTheSurfaceTheirIdNames) {
  const RenderedScene r = Render(GetParam(), 5, /*noisy=*/false);
  const PointCloud cloud = BackProject(MakeObservation(r));
  ASSERT_GT(cloud.size(), 100000u);
  std::vector<TriangleMesh> items;
  for (const sim::SceneItem& item : r.scene.items) items.push_back(item.MeshInB());

  // Every 7th point: ~40k brute-force point-to-mesh distances.
  std::vector<double> error;
  for (size_t p = 0; p < cloud.size(); p += 7) {
    const TriangleMesh* mesh = ElementMesh(r.scene, items, cloud.id[p]);
    ASSERT_NE(mesh, nullptr) << "a point with depth has id " << int{cloud.id[p]};
    error.push_back(DistanceToMesh(cloud.p_B[p], *mesh));
  }
  const double median = Quantile(error, 0.5);
  const double beyond_5mm = static_cast<double>(std::count_if(error.begin(), error.end(),
                                                              [](double e) { return e > 0.005; })) /
                            error.size();
  RecordProperty("median_error_m", std::to_string(median));
  RecordProperty("fraction_beyond_5mm", std::to_string(beyond_5mm));
  std::cout << GetParam() << ": " << error.size() << " points, median " << median * 1e3
            << " mm, p95 " << Quantile(error, 0.95) * 1e3 << " mm, beyond 5 mm " << beyond_5mm * 100
            << " %\n";
  EXPECT_LE(median, 0.002);
  EXPECT_LE(beyond_5mm, 0.05);
}

TEST_P(BackProjectSceneTest, NoisyPointsLieNearTheSurfaceTheirIdNames) {
  // The default depth noise has sigma 1.2-1.5 mm along the ray at 0.4-0.8 m
  // plus sub-millimetre disparity quantisation.
  const RenderedScene r = Render(GetParam(), 5, /*noisy=*/true);
  const PointCloud cloud = BackProject(MakeObservation(r));
  std::vector<TriangleMesh> items;
  for (const sim::SceneItem& item : r.scene.items) items.push_back(item.MeshInB());
  std::vector<double> error;
  for (size_t p = 0; p < cloud.size(); p += 7) {
    const TriangleMesh* mesh = ElementMesh(r.scene, items, cloud.id[p]);
    ASSERT_NE(mesh, nullptr);
    error.push_back(DistanceToMesh(cloud.p_B[p], *mesh));
  }
  std::cout << GetParam() << " (depth noise): median " << Quantile(error, 0.5) * 1e3 << " mm, p95 "
            << Quantile(error, 0.95) * 1e3 << " mm\n";
  EXPECT_LE(Quantile(error, 0.5), 0.002);
  EXPECT_LE(Quantile(error, 0.95), 0.006);
}

INSTANTIATE_TEST_SUITE_P(Families, BackProjectSceneTest,
                         ::testing::Values("default", "deformed", "high_clutter"));

TEST(BackProjectTest, OnePointPerPixelWithDepthInRowMajorOrder) {
  const RenderedScene r = Render("default", 2, /*noisy=*/true);
  const Observation obs = MakeObservation(r);
  const PointCloud cloud = BackProject(obs);
  const int with_depth = cv::countNonZero(obs.depth > 0);
  ASSERT_EQ(static_cast<int>(cloud.size()), with_depth);
  ASSERT_EQ(cloud.n_B.size(), cloud.size());
  ASSERT_EQ(cloud.id.size(), cloud.size());
  ASSERT_EQ(cloud.pixel.size(), cloud.size());
  EXPECT_TRUE(std::is_sorted(cloud.pixel.begin(), cloud.pixel.end()));
  // The point reprojects to its own pixel, and its id is the mask's.
  const Eigen::Isometry3d X_CB = obs.X_BC.inverse();
  for (size_t p = 0; p < cloud.size(); p += 997) {
    const int u = cloud.pixel[p] % obs.intrinsics.width, v = cloud.pixel[p] / obs.intrinsics.width;
    const Eigen::Vector3d p_C = X_CB * cloud.p_B[p];
    const Eigen::Vector3d uv = obs.intrinsics.K() * p_C / p_C.z();
    EXPECT_NEAR(uv.x(), u, 1e-3);
    EXPECT_NEAR(uv.y(), v, 1e-3);
    EXPECT_NEAR(p_C.z(), obs.depth.at<float>(v, u), 1e-6);
    EXPECT_EQ(cloud.id[p], obs.mask.at<uint8_t>(v, u));
  }
}

TEST(BackProjectTest, NormalsAreUnitFaceTheCameraAndMatchTheBackWall) {
  const RenderedScene r = Render("default", 2, /*noisy=*/false);
  const PointCloud cloud = BackProject(MakeObservation(r));
  const Eigen::Vector3d eye_B = r.scene.X_BC.translation();
  const int back = WallMaskId(WallFace::kBack);
  int known = 0, back_points = 0, back_agree = 0;
  for (size_t p = 0; p < cloud.size(); ++p) {
    const Eigen::Vector3d& n = cloud.n_B[p];
    if (n.isZero()) continue;
    ++known;
    ASSERT_NEAR(n.norm(), 1.0, 1e-6);
    ASSERT_GE(n.dot(eye_B - cloud.p_B[p]), 0.0);
    if (cloud.id[p] == back) {
      ++back_points;
      // The default back wall bulges by at most 1.2 cm: its normal stays within ~15 deg of -x.
      back_agree += -n.x() > std::cos(15 * M_PI / 180);
    }
  }
  EXPECT_GT(known, 0.9 * cloud.size());
  ASSERT_GT(back_points, 1000);
  EXPECT_GT(back_agree, 0.98 * back_points);
}

TEST(BackProjectTest, PixelsWithoutReturnAreSkipped) {
  const RenderedScene r = Render("default", 2, /*noisy=*/false);
  Observation obs = MakeObservation(r);
  obs.depth = obs.depth.clone();
  const size_t before = BackProject(obs).size();
  obs.depth.at<float>(100, 100) = std::numeric_limits<float>::quiet_NaN();
  obs.depth.at<float>(101, 100) = std::numeric_limits<float>::infinity();
  obs.depth.at<float>(102, 100) = -1.0f;
  obs.depth.at<float>(103, 100) = 0.0f;
  int had_depth = 0;
  for (int v = 100; v < 104; ++v) had_depth += r.view.depth.at<float>(v, 100) > 0;
  EXPECT_EQ(BackProject(obs).size(), before - had_depth);
}

TEST(BackProjectTest, TakesAFewMilliseconds) {
  // Reported, not asserted (DESIGN.md §8: no wall-clock thresholds in unit tests).
  const RenderedScene r = Render("default", 2, /*noisy=*/true);
  const Observation obs = MakeObservation(r);
  std::vector<double> ms;
  for (int i = 0; i < 10; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const PointCloud cloud = BackProject(obs);
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    ASSERT_GT(cloud.size(), 0u);
  }
  std::sort(ms.begin(), ms.end());
  std::cout << "BackProject 640x480: min " << ms.front() << " ms, median " << ms[ms.size() / 2]
            << " ms\n";
  RecordProperty("median_ms", std::to_string(ms[ms.size() / 2]));
}

// --- Refused observations -------------------------------------------------------------

Observation SmallValidObservation() {
  Observation obs;
  obs.intrinsics.width = 8;
  obs.intrinsics.height = 6;
  obs.depth = cv::Mat(6, 8, CV_32F, cv::Scalar(0.5));
  obs.mask = cv::Mat(6, 8, CV_8U, cv::Scalar(WallMaskId(WallFace::kBack)));
  return obs;
}

std::string Refusal(const Observation& obs) {
  try {
    BackProject(obs);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(CheckObservationTest, AcceptsAValidObservation) {
  EXPECT_TRUE(CheckObservation(SmallValidObservation()).ok());
  EXPECT_EQ(BackProject(SmallValidObservation()).size(), 48u);
}

TEST(CheckObservationTest, RefusesDepthWhoseSizeDisagreesWithTheIntrinsics) {
  Observation obs = SmallValidObservation();
  obs.intrinsics.width = 640;
  obs.intrinsics.height = 480;
  obs.depth = cv::Mat(240, 320, CV_32F, cv::Scalar(0.5));
  obs.mask = cv::Mat(480, 640, CV_8U, cv::Scalar(1));
  EXPECT_EQ(Refusal(obs), "observation: depth = 320x240, must match the intrinsics 640x480");
}

TEST(CheckObservationTest, RefusesNonFloatDepth) {
  Observation obs = SmallValidObservation();
  obs.depth = cv::Mat(6, 8, CV_16U, cv::Scalar(5000));
  EXPECT_THAT(Refusal(obs), HasSubstr("observation: depth.type = CV_16UC1, must be CV_32FC1"));
  obs.depth = cv::Mat();
  EXPECT_THAT(Refusal(obs), HasSubstr("observation: depth.type = empty, must be CV_32FC1"));
}

TEST(CheckObservationTest, RefusesAMaskOfTheWrongSizeOrType) {
  Observation obs = SmallValidObservation();
  obs.mask = cv::Mat(6, 7, CV_8U, cv::Scalar(1));
  EXPECT_EQ(Refusal(obs), "observation: mask = 7x6, must match the intrinsics 8x6");
  obs.mask = cv::Mat(6, 8, CV_16U, cv::Scalar(1));
  EXPECT_THAT(Refusal(obs), HasSubstr("observation: mask.type = CV_16UC1, must be CV_8UC1"));
}

TEST(CheckObservationTest, RefusesAnEmptyMask) {
  const std::string kEmpty = "observation: mask = empty, must label at least one wall or object";
  Observation obs = SmallValidObservation();
  obs.mask = cv::Mat(6, 8, CV_8U, cv::Scalar(kMaskBackground));
  EXPECT_THAT(Refusal(obs), HasSubstr(kEmpty));
  // Background and lip only still labels no wall and no object; so do the unused ids 7..9.
  obs.mask.row(5).setTo(kMaskLip);
  obs.mask.row(4).setTo(8);
  EXPECT_THAT(Refusal(obs), HasSubstr(kEmpty));
  // One object pixel is enough.
  obs.mask.at<uint8_t>(0, 0) = kFirstItemId;
  EXPECT_EQ(Refusal(obs), "(accepted)");
}

TEST(CheckObservationTest, RefusesBadIntrinsics) {
  Observation obs = SmallValidObservation();
  obs.intrinsics.fx = 0;
  EXPECT_EQ(Refusal(obs), "observation: intrinsics.fx = 0, must be finite and > 0");
}

TEST(CheckObservationTest, NamesTheSourceItIsGiven) {
  Observation obs = SmallValidObservation();
  obs.mask.setTo(0);
  try {
    CheckObservation(obs).ThrowInputErrorIfAny("runs/x/scene-7");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("runs/x/scene-7: mask = empty"));
  }
}

}  // namespace
}  // namespace stowsim::perception
