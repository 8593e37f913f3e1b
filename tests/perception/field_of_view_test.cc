// Baseline inputs (perception/field_of_view.h). Invariants:
//  - FieldOfViewCrop: a dot painted in the image at the projection of p_B =
//    (0, y, z) appears in the crop at column (0.15 - y) / step - 0.5 and row
//    (0.30 - z) / step - 0.5 (step = 0.30 / size), within 0.1 px, for a camera
//    that is off-centre and rolled; (0, y, z) and (0, -y, z) land on columns c
//    and size - 1 - c of the same row; bad inputs are refused by field and rule.
//  - FieldOfViewPoints: every point returned lies in the half-open voxel box,
//    there are exactly `count`, distinct when the box holds enough, the same
//    seed gives the same list, another seed another; fewer points cycle in
//    cloud order; none give an empty list.
// The point-cloud tests take their seed from STOWSIM_TEST_SEED (default 7).
#include "perception/field_of_view.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/rng.h"

namespace stowsim::perception {
namespace {

using ::testing::HasSubstr;

constexpr int kCropSize = 128;

uint64_t TestSeed() {
  const char* text = std::getenv("STOWSIM_TEST_SEED");
  return text != nullptr ? std::strtoull(text, nullptr, 10) : 7;
}

/// A camera 0.45 m in front of the pod, a little above it and off to the left,
/// looking along about +x of B and rolled by 4 degrees, so that nothing about
/// the image is symmetric.
Eigen::Isometry3d FrontCamera() {
  Eigen::Isometry3d X_BC = LookAt(Eigen::Vector3d(-0.45, 0.03, 0.20),
                                  Eigen::Vector3d(0.15, -0.01, 0.13), Eigen::Vector3d::UnitZ());
  X_BC.linear() = X_BC.linear() * Eigen::AngleAxisd(4 * M_PI / 180, Eigen::Vector3d::UnitZ());
  return X_BC;
}

/// A black image with a blue Gaussian dot (sigma 2.5 px) centred on the
/// sub-pixel projection of p_B.
cv::Mat DotImage(const CameraIntrinsics& k, const Eigen::Isometry3d& X_BC,
                 const Eigen::Vector3d& p_B) {
  const Eigen::Vector3d p_C = X_BC.inverse() * p_B;
  EXPECT_GT(p_C.z(), 0);
  const Eigen::Vector2d uv = k.Project(p_C);
  cv::Mat image(k.height, k.width, CV_8UC3, cv::Scalar(0, 0, 0));
  const double sigma = 2.5;
  for (int v = static_cast<int>(uv.y()) - 10; v <= static_cast<int>(uv.y()) + 10; ++v) {
    for (int u = static_cast<int>(uv.x()) - 10; u <= static_cast<int>(uv.x()) + 10; ++u) {
      if (u < 0 || v < 0 || u >= k.width || v >= k.height) continue;
      const double d2 = (Eigen::Vector2d(u, v) - uv).squaredNorm();
      image.at<cv::Vec3b>(v, u)[0] =
          cv::saturate_cast<uint8_t>(255 * std::exp(-d2 / (2 * sigma * sigma)));
    }
  }
  return image;
}

/// Intensity-weighted centre (column, row) of the crop's blue channel.
Eigen::Vector2d Centroid(const cv::Mat& crop) {
  double sum = 0, c_sum = 0, r_sum = 0;
  for (int r = 0; r < crop.rows; ++r) {
    for (int c = 0; c < crop.cols; ++c) {
      const double w = crop.at<cv::Vec3b>(r, c)[0];
      sum += w;
      c_sum += w * c;
      r_sum += w * r;
    }
  }
  EXPECT_GT(sum, 0) << "the dot is not in the crop";
  return {c_sum / sum, r_sum / sum};
}

/// The crop pixel whose centre shows (0, y, z), by the documented formula.
Eigen::Vector2d PredictedPixel(double y, double z, int size) {
  const double step = 0.30 / size;
  return {(0.15 - y) / step - 0.5, (0.30 - z) / step - 0.5};
}

Eigen::Vector2d DotInCrop(double y, double z) {
  const CameraIntrinsics k;
  const Eigen::Isometry3d X_BC = FrontCamera();
  const cv::Mat crop = FieldOfViewCrop(DotImage(k, X_BC, {0, y, z}), k, X_BC, kCropSize);
  EXPECT_EQ(crop.type(), CV_8UC3);
  EXPECT_EQ(crop.cols, kCropSize);
  EXPECT_EQ(crop.rows, kCropSize);
  // The dot is blue only: the crop keeps the BGR channel order.
  std::vector<cv::Mat> channels;
  cv::split(crop, channels);
  EXPECT_EQ(cv::countNonZero(channels[1]) + cv::countNonZero(channels[2]), 0);
  return Centroid(crop);
}

TEST(FieldOfViewCropTest, DotAppearsWhereTheFormulaPutsItsPoint) {
  double worst = 0;
  for (const double y : {-0.12, -0.03, 0.0, 0.07, 0.13}) {
    for (const double z : {0.02, 0.15, 0.28}) {
      SCOPED_TRACE("p_B = (0, " + std::to_string(y) + ", " + std::to_string(z) + ")");
      const Eigen::Vector2d got = DotInCrop(y, z);
      const Eigen::Vector2d want = PredictedPixel(y, z, kCropSize);
      // Measured error ~0.01 px; 0.1 px still catches a half-pixel slip in
      // the (c + 0.5) convention.
      EXPECT_NEAR(got.x(), want.x(), 0.1);
      EXPECT_NEAR(got.y(), want.y(), 0.1);
      worst = std::max(worst, (got - want).cwiseAbs().maxCoeff());
    }
  }
  std::cout << "dot position error: at most " << worst << " crop px\n";
  RecordProperty("max_error_px", std::to_string(worst));
}

TEST(FieldOfViewCropTest, MirroringBInYFlipsTheCropHorizontally) {
  for (const auto& [y, z] : {std::pair{0.04, 0.05}, std::pair{0.11, 0.22}, std::pair{0.14, 0.14}}) {
    SCOPED_TRACE("y = " + std::to_string(y) + ", z = " + std::to_string(z));
    const Eigen::Vector2d left = DotInCrop(y, z);
    const Eigen::Vector2d right = DotInCrop(-y, z);
    // A half-pixel slip would put the sum 1 px off.
    EXPECT_NEAR(left.x() + right.x(), kCropSize - 1, 0.1);
    EXPECT_NEAR(left.y(), right.y(), 0.1);
    EXPECT_LT(left.x(), right.x());  // +y of B is the crop's left
  }
}

TEST(FieldOfViewCropTest, PixelsOutsideTheImageAreBlack) {
  // From 0.20 m the face is ~790 px wide: its left and right edges leave the
  // 640 px image, its middle does not.
  const CameraIntrinsics k;
  const Eigen::Isometry3d X_BC = LookAt(Eigen::Vector3d(-0.20, 0, 0.15),
                                        Eigen::Vector3d(0.1, 0, 0.15), Eigen::Vector3d::UnitZ());
  const cv::Mat grey(k.height, k.width, CV_8UC3, cv::Scalar(90, 120, 150));
  const cv::Mat crop = FieldOfViewCrop(grey, k, X_BC, 64);
  EXPECT_EQ(crop.at<cv::Vec3b>(32, 0), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(crop.at<cv::Vec3b>(32, 63), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(crop.at<cv::Vec3b>(32, 32), cv::Vec3b(90, 120, 150));
}

std::string Refusal(const cv::Mat& bgr, const CameraIntrinsics& k, const Eigen::Isometry3d& X_BC,
                    int size) {
  try {
    FieldOfViewCrop(bgr, k, X_BC, size);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(FieldOfViewCropTest, RefusesAnImageThatIsNotBgr) {
  const CameraIntrinsics k;
  EXPECT_EQ(Refusal(cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)), k, FrontCamera(), 64),
            "FieldOfViewCrop: bgr.type = CV_8UC1, must be CV_8UC3 (BGR)");
  EXPECT_EQ(Refusal(cv::Mat(), k, FrontCamera(), 64),
            "FieldOfViewCrop: bgr.type = empty, must be CV_8UC3 (BGR)");
}

TEST(FieldOfViewCropTest, RefusesAnImageWhoseSizeDisagreesWithTheIntrinsics) {
  const CameraIntrinsics k;
  EXPECT_EQ(Refusal(cv::Mat(240, 320, CV_8UC3), k, FrontCamera(), 64),
            "FieldOfViewCrop: bgr = 320x240, must match the intrinsics 640x480");
}

TEST(FieldOfViewCropTest, RefusesACropSmallerThanEight) {
  const CameraIntrinsics k;
  const cv::Mat image(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_EQ(Refusal(image, k, FrontCamera(), 7), "FieldOfViewCrop: size = 7, must be >= 8");
  EXPECT_EQ(Refusal(image, k, FrontCamera(), 8), "(accepted)");
}

TEST(FieldOfViewCropTest, RefusesAFaceBehindTheCamera) {
  const CameraIntrinsics k;
  const cv::Mat image(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  // In front of the pod but looking away from it (along -x of B).
  const Eigen::Isometry3d away = LookAt(Eigen::Vector3d(-0.45, 0, 0.15),
                                        Eigen::Vector3d(-1.0, 0, 0.15), Eigen::Vector3d::UnitZ());
  EXPECT_EQ(Refusal(image, k, away, 64),
            "FieldOfViewCrop: X_BC = face corner (0, 0.150, 0.000) at z_C -0.450, the plane "
            "x = 0 of B must lie in front of the camera (z_C > 1 mm)");
  // Inside the box: part of the face is behind.
  const Eigen::Isometry3d inside = LookAt(
      Eigen::Vector3d(0.05, 0, 0.15), Eigen::Vector3d(0.05, 1.0, 0.15), Eigen::Vector3d::UnitZ());
  EXPECT_THAT(Refusal(image, k, inside, 64),
              HasSubstr("must lie in front of the camera (z_C > 1 mm)"));
}

// --- FieldOfViewPoints --------------------------------------------------------------

bool InBox(const Eigen::Vector3f& p) {
  return p.x() >= 0.0f && p.x() < 0.30f && p.y() >= -0.15f && p.y() < 0.15f && p.z() >= 0.0f &&
         p.z() < 0.30f;
}

std::tuple<float, float, float> Key(const Eigen::Vector3f& p) { return {p.x(), p.y(), p.z()}; }

/// `inside` distinct points drawn in the box, the box's closed lower corner
/// (inside), and points on or beyond its upper faces, below it and NaN
/// (outside), interleaved.
PointCloud MixedCloud(int inside, uint64_t seed) {
  PointCloud cloud;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Eigen::Vector3d> outside = {
      {0.30, 0.0, 0.1},  {0.1, 0.15, 0.1},  {0.1, 0.0, 0.30}, {-1e-4, 0.0, 0.1},
      {0.1, -0.1501, 0}, {0.1, 0.0, -0.01}, {nan, 0.0, 0.1},  {0.5, 0.4, 0.9}};
  Rng rng(seed);
  cloud.p_B.push_back({0.0, -0.15, 0.0});
  for (int i = 1; i < inside; ++i) {
    cloud.p_B.push_back({rng.Uniform(0, 0.30), rng.Uniform(-0.15, 0.15), rng.Uniform(0, 0.30)});
    if (i % 50 == 0) cloud.p_B.push_back(outside[(i / 50) % outside.size()]);
  }
  for (const Eigen::Vector3d& p : outside) cloud.p_B.push_back(p);
  for (size_t i = 0; i < cloud.size(); ++i) cloud.pixel.push_back(static_cast<int>(i));
  return cloud;
}

TEST(FieldOfViewPointsTest, DrawsCountDistinctPointsOfTheBox) {
  const uint64_t seed = TestSeed();
  const PointCloud cloud = MixedCloud(1000, seed);
  const std::vector<Eigen::Vector3f> points = FieldOfViewPoints(cloud, 256, seed);
  ASSERT_EQ(points.size(), 256u);
  std::set<std::tuple<float, float, float>> seen;
  for (const Eigen::Vector3f& p : points) {
    EXPECT_TRUE(InBox(p)) << p.transpose();
    EXPECT_TRUE(seen.insert(Key(p)).second) << "drawn twice: " << p.transpose();
  }
}

TEST(FieldOfViewPointsTest, AllOfTheBoxIsTheHalfOpenBox) {
  // count = n: a permutation of exactly the inside points, the lower corner included.
  const PointCloud cloud = MixedCloud(400, TestSeed());
  std::set<std::tuple<float, float, float>> want;
  for (const Eigen::Vector3d& p : cloud.p_B)
    if (p.x() >= 0 && p.x() < 0.30 && p.y() >= -0.15 && p.y() < 0.15 && p.z() >= 0 && p.z() < 0.30)
      want.insert(Key(p.cast<float>()));
  ASSERT_EQ(want.size(), 400u);
  const std::vector<Eigen::Vector3f> points = FieldOfViewPoints(cloud, 400, TestSeed());
  std::set<std::tuple<float, float, float>> got;
  for (const Eigen::Vector3f& p : points) got.insert(Key(p));
  EXPECT_EQ(got, want);
  EXPECT_EQ(got.count(Key(Eigen::Vector3f(0, -0.15f, 0))), 1u);
}

TEST(FieldOfViewPointsTest, SameSeedSamePointsOtherSeedOthers) {
  const uint64_t seed = TestSeed();
  const PointCloud cloud = MixedCloud(1000, seed);
  const std::vector<Eigen::Vector3f> a = FieldOfViewPoints(cloud, 128, seed);
  const std::vector<Eigen::Vector3f> b = FieldOfViewPoints(cloud, 128, seed);
  const std::vector<Eigen::Vector3f> c = FieldOfViewPoints(cloud, 128, seed + 1);
  EXPECT_EQ(a, b);
  // Another seed selects another set, not just another order.
  std::set<std::tuple<float, float, float>> sa, sc;
  for (const Eigen::Vector3f& p : a) sa.insert(Key(p));
  for (const Eigen::Vector3f& p : c) sc.insert(Key(p));
  EXPECT_NE(sa, sc);
}

TEST(FieldOfViewPointsTest, FewerPointsThanCountCycleInCloudOrder) {
  PointCloud cloud;
  cloud.p_B = {{0.5, 0, 0}, {0.01, 0.02, 0.03}, {0.1, -0.1, 0.2}, {0, 0, -1}, {0.29, 0.149, 0.29}};
  const std::vector<Eigen::Vector3f> inside = {
      cloud.p_B[1].cast<float>(), cloud.p_B[2].cast<float>(), cloud.p_B[4].cast<float>()};
  const std::vector<Eigen::Vector3f> points = FieldOfViewPoints(cloud, 8, TestSeed());
  ASSERT_EQ(points.size(), 8u);
  for (size_t i = 0; i < points.size(); ++i) EXPECT_EQ(points[i], inside[i % 3]) << i;
}

TEST(FieldOfViewPointsTest, NoPointInTheBoxGivesNothing) {
  PointCloud cloud;
  cloud.p_B = {{-0.1, 0, 0.1}, {0.1, 0.2, 0.1}, {0.30, 0, 0.1}};
  EXPECT_TRUE(FieldOfViewPoints(cloud, 16, TestSeed()).empty());
  EXPECT_TRUE(FieldOfViewPoints(PointCloud{}, 16, TestSeed()).empty());
  EXPECT_TRUE(FieldOfViewPoints(MixedCloud(10, TestSeed()), 0, TestSeed()).empty());
  EXPECT_THROW(FieldOfViewPoints(cloud, -1, TestSeed()), std::invalid_argument);
}

}  // namespace
}  // namespace stowsim::perception
