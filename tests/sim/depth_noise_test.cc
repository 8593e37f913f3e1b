/// @file Tests of the depth-sensor noise model on synthetic depth images.
///
/// Invariants checked (each on images built inline: planes, a tilted plane, a
/// step edge, a hole):
///  - disabled config returns a bit-identical deep copy;
///  - the same seed gives a bit-identical image, another seed a different one;
///  - the axial noise has mean 0 and the modelled sigma(z), growing with depth;
///  - grazing surfaces lose pixels, fronto-parallel ones none;
///  - edge dropouts stay within edge_width_px of a depth jump or a hole;
///  - quantised depths are exactly bf / (k * step) for integer k;
///  - bad input throws std::invalid_argument with a message naming the sizes,
///    and a bad config is reported by field name and value.
/// The statistical tests draw with the seed in $STOWSIM_TEST_SEED (default
/// 20240601) so that a failure can be replayed; their tolerances are many
/// standard errors wide, so any seed should pass.

#include "sim/depth_noise.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core/utility.hpp>

namespace stowsim::sim {
namespace {

uint64_t TestSeed() {
  const char* env = std::getenv("STOWSIM_TEST_SEED");
  return env != nullptr ? std::strtoull(env, nullptr, 10) : 20240601ULL;
}

CameraIntrinsics Intrinsics(int width, int height, double f) {
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = f;
  k.cx = (width - 1) / 2.0;
  k.cy = (height - 1) / 2.0;
  return k;
}

cv::Mat Plane(const CameraIntrinsics& k, float z) {
  return cv::Mat(k.height, k.width, CV_32FC1, cv::Scalar(z));
}

/// A plane through (0, 0, z_centre) in C whose normal is tilted by tilt_deg
/// from the optical axis about the camera y axis: n = (sin a, 0, -cos a).
cv::Mat TiltedPlane(const CameraIntrinsics& k, double tilt_deg, double z_centre) {
  const double a = tilt_deg * M_PI / 180.0;
  cv::Mat depth(k.height, k.width, CV_32FC1);
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const double x = (u - k.cx) / k.fx;
      depth.at<float>(v, u) =
          static_cast<float>(z_centre * std::cos(a) / (std::cos(a) - x * std::sin(a)));
    }
  }
  return depth;
}

/// Columns u < step_col at z_left, the rest at z_right.
cv::Mat StepEdge(const CameraIntrinsics& k, int step_col, float z_left, float z_right) {
  cv::Mat depth = Plane(k, z_left);
  depth.colRange(step_col, k.width).setTo(z_right);
  return depth;
}

bool BitIdentical(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int v = 0; v < a.rows; ++v) {
    if (std::memcmp(a.ptr(v), b.ptr(v), a.cols * a.elemSize()) != 0) return false;
  }
  return true;
}

int CountZeros(const cv::Mat& depth) { return depth.rows * depth.cols - cv::countNonZero(depth); }

DepthNoiseConfig AxialOnly() {
  DepthNoiseConfig config;
  config.grazing_dropout_max = 0.0;
  config.edge_dropout = 0.0;
  config.quantize = false;
  return config;
}

DepthNoiseConfig NoAxial() {
  DepthNoiseConfig config;
  config.sigma_base = 0.0;
  config.sigma_quadratic = 0.0;
  return config;
}

double Sigma(const DepthNoiseConfig& c, double z) {
  return c.sigma_base + c.sigma_quadratic * (z - c.sigma_z0) * (z - c.sigma_z0);
}

TEST(DepthNoiseTest, DisabledReturnsBitIdenticalDeepCopy) {
  const CameraIntrinsics k = Intrinsics(64, 48, 60.0);
  cv::Mat depth = StepEdge(k, 20, 0.5f, 0.9f);
  depth.at<float>(10, 10) = 0.0f;
  depth.at<float>(11, 11) = std::numeric_limits<float>::quiet_NaN();
  DepthNoiseConfig config;
  config.enabled = false;
  const cv::Mat out = ApplyDepthNoise(depth, k, config, TestSeed());
  EXPECT_TRUE(BitIdentical(out, depth));
  EXPECT_NE(out.data, depth.data);
}

TEST(DepthNoiseTest, SameSeedGivesBitIdenticalOutput) {
  const CameraIntrinsics k;
  cv::Mat depth = TiltedPlane(k, 50.0, 0.6);
  depth.colRange(400, 500).setTo(0.45f);  // an object in front: two step edges
  const cv::Mat a = ApplyDepthNoise(depth, k, DepthNoiseConfig(), TestSeed());
  const cv::Mat b = ApplyDepthNoise(depth, k, DepthNoiseConfig(), TestSeed());
  EXPECT_TRUE(BitIdentical(a, b));
}

TEST(DepthNoiseTest, ResultDoesNotDependOnThreadCount) {
  const CameraIntrinsics k;
  const cv::Mat depth = StepEdge(k, 320, 0.5f, 0.7f);
  const cv::Mat parallel = ApplyDepthNoise(depth, k, DepthNoiseConfig(), TestSeed());
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const cv::Mat serial = ApplyDepthNoise(depth, k, DepthNoiseConfig(), TestSeed());
  cv::setNumThreads(threads);
  EXPECT_TRUE(BitIdentical(parallel, serial));
}

TEST(DepthNoiseTest, DifferentSeedGivesDifferentOutput) {
  const CameraIntrinsics k;
  const cv::Mat depth = Plane(k, 0.5f);
  const cv::Mat a = ApplyDepthNoise(depth, k, DepthNoiseConfig(), TestSeed());
  const cv::Mat b = ApplyDepthNoise(depth, k, DepthNoiseConfig(), TestSeed() + 1);
  // Quantisation levels are ~0.8 mm apart at 0.5 m and sigma is 1.2 mm, so
  // independent draws land on different levels for most pixels.
  EXPECT_GT(cv::countNonZero(a != b), depth.rows * depth.cols / 2);
}

TEST(DepthNoiseTest, AxialNoiseHasZeroMeanAndModelledSigmaGrowingWithDepth) {
  const CameraIntrinsics k;
  const DepthNoiseConfig config = AxialOnly();
  double measured_sigma[2];
  const double depths[2] = {0.5, 0.9};
  for (int i = 0; i < 2; ++i) {
    const cv::Mat depth = Plane(k, static_cast<float>(depths[i]));
    const cv::Mat out = ApplyDepthNoise(depth, k, config, TestSeed() + i);
    ASSERT_EQ(CountZeros(out), 0);
    const double sigma = Sigma(config, depths[i]);
    double sum = 0.0, sum_sq = 0.0;
    int beyond_2_sigma = 0;
    for (int v = 0; v < out.rows; ++v) {
      for (int u = 0; u < out.cols; ++u) {
        const double e = static_cast<double>(out.at<float>(v, u)) - depth.at<float>(v, u);
        sum += e;
        sum_sq += e * e;
        beyond_2_sigma += std::abs(e) > 2.0 * sigma;
      }
    }
    const double n = out.rows * out.cols;
    const double mean = sum / n;
    measured_sigma[i] = std::sqrt((sum_sq - n * mean * mean) / (n - 1));
    // The standard error of the sigma estimate is sigma / sqrt(2 n) = 0.13 %.
    EXPECT_NEAR(measured_sigma[i], sigma, 0.05 * sigma) << "z = " << depths[i];
    EXPECT_LT(std::abs(mean), 4.0 * sigma / std::sqrt(n)) << "z = " << depths[i];
    // Gaussian shape: P(|e| > 2 sigma) = 4.55 %, binomial sd 0.04 % at n = 307200.
    const double p2 = std::erfc(2.0 / std::sqrt(2.0));
    EXPECT_NEAR(beyond_2_sigma / n, p2, 5.0 * std::sqrt(p2 * (1.0 - p2) / n))
        << "z = " << depths[i];
  }
  EXPECT_GT(measured_sigma[1], measured_sigma[0]);
}

TEST(DepthNoiseTest, PlaneTiltedTo85DegreesLosesMostPixels) {
  // A narrow field of view keeps the view angle within 82.7-87.3 degrees, so
  // the expected dropout is 0.9 * (85 - 70) / 20 = 0.675 on average.
  const CameraIntrinsics k = Intrinsics(160, 120, 2000.0);
  DepthNoiseConfig config = NoAxial();
  config.edge_dropout = 0.0;
  config.quantize = false;
  const cv::Mat out = ApplyDepthNoise(TiltedPlane(k, 85.0, 0.5), k, config, TestSeed());
  const double dropped = static_cast<double>(CountZeros(out)) / (k.width * k.height);
  EXPECT_GT(dropped, 0.62);
  EXPECT_LT(dropped, 0.73);
}

TEST(DepthNoiseTest, PlaneTiltedBelowGrazingStartLosesNone) {
  const CameraIntrinsics k = Intrinsics(160, 120, 2000.0);
  DepthNoiseConfig config = NoAxial();
  config.edge_dropout = 0.0;
  const cv::Mat out = ApplyDepthNoise(TiltedPlane(k, 65.0, 0.5), k, config, TestSeed());
  EXPECT_EQ(CountZeros(out), 0);
}

TEST(DepthNoiseTest, FrontoParallelPlaneLosesNone) {
  // All other terms at their defaults: no edges inside the image, no grazing.
  const CameraIntrinsics k;
  const cv::Mat out = ApplyDepthNoise(Plane(k, 0.5f), k, NoAxial(), TestSeed());
  EXPECT_EQ(CountZeros(out), 0);
}

TEST(DepthNoiseTest, EdgeDropoutsStayOnTheStepColumns) {
  // Jump pixels are columns 319 and 320; edge_width_px = 1 widens that to 318-321.
  const CameraIntrinsics k;
  const int step_col = 320;
  const DepthNoiseConfig config;
  const cv::Mat out = ApplyDepthNoise(StepEdge(k, step_col, 0.5f, 0.55f), k, config, TestSeed());
  int on_edge = 0, off_edge = 0;
  for (int v = 0; v < out.rows; ++v) {
    for (int u = 0; u < out.cols; ++u) {
      if (out.at<float>(v, u) != 0.0f) continue;
      const bool near =
          u >= step_col - 1 - config.edge_width_px && u <= step_col + config.edge_width_px;
      (near ? on_edge : off_edge)++;
    }
  }
  EXPECT_EQ(off_edge, 0);
  // 4 columns x 480 rows at p = 0.5: 960 +- 22 expected.
  const double edge_pixels = 4.0 * k.height;
  EXPECT_GT(on_edge, 0.42 * edge_pixels);
  EXPECT_LT(on_edge, 0.58 * edge_pixels);
}

TEST(DepthNoiseTest, EdgeWidthZeroDropsOnlyJumpPixels) {
  const CameraIntrinsics k;
  const int step_col = 320;
  DepthNoiseConfig config;
  config.edge_width_px = 0;
  config.edge_dropout = 1.0;
  const cv::Mat out = ApplyDepthNoise(StepEdge(k, step_col, 0.5f, 0.55f), k, config, TestSeed());
  for (int v = 0; v < out.rows; ++v) {
    for (int u = 0; u < out.cols; ++u) {
      const bool jump = u == step_col - 1 || u == step_col;
      ASSERT_EQ(out.at<float>(v, u) == 0.0f, jump) << "u = " << u << ", v = " << v;
    }
  }
}

TEST(DepthNoiseTest, NeighbourWithoutReturnCountsAsEdge) {
  // A 10x10 hole in a plane. The jump pixels are those 4-adjacent to the hole;
  // with edge_dropout = 1 everything within edge_width_px of one (square
  // kernel) goes, and nothing else does.
  const CameraIntrinsics k = Intrinsics(64, 48, 60.0);
  cv::Mat depth = Plane(k, 0.5f);
  const cv::Rect hole(20, 15, 10, 10);
  depth(hole).setTo(0.0f);
  DepthNoiseConfig config;
  config.edge_dropout = 1.0;
  const cv::Mat out = ApplyDepthNoise(depth, k, config, TestSeed());
  const auto in_hole = [&](int u, int v) { return hole.contains(cv::Point(u, v)); };
  const auto is_jump = [&](int u, int v) {
    return !in_hole(u, v) &&
           (in_hole(u - 1, v) || in_hole(u + 1, v) || in_hole(u, v - 1) || in_hole(u, v + 1));
  };
  const int w = config.edge_width_px;
  int ring = 0;
  for (int v = 0; v < out.rows; ++v) {
    for (int u = 0; u < out.cols; ++u) {
      bool expect_zero = in_hole(u, v);
      for (int dv = -w; dv <= w; ++dv) {
        for (int du = -w; du <= w; ++du) expect_zero = expect_zero || is_jump(u + du, v + dv);
      }
      ring += expect_zero && !in_hole(u, v);
      ASSERT_EQ(out.at<float>(v, u) == 0.0f, expect_zero) << "u = " << u << ", v = " << v;
    }
  }
  EXPECT_EQ(ring, 14 * 14 - 4 - 10 * 10);  // the 2-px ring less its 4 outer corners
}

TEST(DepthNoiseTest, QuantisedDepthsAreDiscreteDisparityLevels) {
  const CameraIntrinsics k;
  const cv::Mat depth = TiltedPlane(k, 40.0, 0.6);  // depths about 0.45-0.9 m
  DepthNoiseConfig config;
  const auto off_level_fraction = [&](const cv::Mat& out) {
    int valid = 0, off_level = 0;
    for (int v = 0; v < out.rows; ++v) {
      for (int u = 0; u < out.cols; ++u) {
        const float z = out.at<float>(v, u);
        if (z == 0.0f) continue;
        ++valid;
        const double steps = std::round(config.quant_bf / z / config.quant_subpixel);
        if (z != static_cast<float>(config.quant_bf / (steps * config.quant_subpixel))) {
          ++off_level;
        }
      }
    }
    EXPECT_GT(valid, out.rows * out.cols / 2);
    return static_cast<double>(off_level) / valid;
  };
  EXPECT_EQ(off_level_fraction(ApplyDepthNoise(depth, k, config, TestSeed())), 0.0);
  // The check has teeth: without quantisation almost no pixel is on a level.
  config.quantize = false;
  EXPECT_GT(off_level_fraction(ApplyDepthNoise(depth, k, config, TestSeed())), 0.9);
}

TEST(DepthNoiseTest, DepthsOutsideWorkingRangeBecomeNoReturn) {
  const CameraIntrinsics k = Intrinsics(64, 48, 60.0);
  DepthNoiseConfig config = NoAxial();
  config.edge_dropout = 0.0;
  EXPECT_EQ(CountZeros(ApplyDepthNoise(StepEdge(k, 32, 0.1f, 3.5f), k, config, TestSeed())),
            64 * 48);
  EXPECT_EQ(CountZeros(ApplyDepthNoise(StepEdge(k, 32, 0.2f, 2.9f), k, config, TestSeed())), 0);
}

TEST(DepthNoiseTest, WrongTypeThrowsNamingBothSizes) {
  const CameraIntrinsics k;
  const cv::Mat depth(480, 640, CV_16UC1, cv::Scalar(500));
  try {
    ApplyDepthNoise(depth, k, DepthNoiseConfig(), TestSeed());
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("CV_16UC1"), std::string::npos) << message;
    EXPECT_NE(message.find("CV_32FC1"), std::string::npos) << message;
    EXPECT_NE(message.find("depth image is 640x480"), std::string::npos) << message;
    EXPECT_NE(message.find("intrinsics are 640x480"), std::string::npos) << message;
  }
}

TEST(DepthNoiseTest, WrongSizeThrowsNamingBothSizes) {
  const CameraIntrinsics k;
  const cv::Mat depth(240, 320, CV_32FC1, cv::Scalar(0.5));
  try {
    ApplyDepthNoise(depth, k, DepthNoiseConfig(), TestSeed());
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("depth image is 320x240"), std::string::npos) << message;
    EXPECT_NE(message.find("intrinsics are 640x480"), std::string::npos) << message;
  }
}

TEST(DepthNoiseTest, InvalidConfigThrowsBeforeAnyWork) {
  const CameraIntrinsics k;
  DepthNoiseConfig config;
  config.sigma_base = -0.001;
  config.enabled = false;  // validated even in noise-free mode
  try {
    ApplyDepthNoise(Plane(k, 0.5f), k, config, TestSeed());
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "DepthNoiseConfig: sigma_base = -0.001, must be >= 0");
  }
}

TEST(DepthNoiseTest, CheckReportsFieldValueAndRule) {
  EXPECT_TRUE(CheckDepthNoiseConfig(DepthNoiseConfig()).ok());
  const auto validate = [](auto mutate) {
    DepthNoiseConfig config;
    mutate(config);
    return CheckDepthNoiseConfig(config).Message();
  };
  EXPECT_EQ(validate([](DepthNoiseConfig& c) { c.sigma_base = -0.001; }),
            "sigma_base = -0.001, must be >= 0");
  EXPECT_EQ(validate([](DepthNoiseConfig& c) { c.grazing_start_deg = 90.0; }),
            "grazing_start_deg = 90, must be in [0, 90)");
  EXPECT_EQ(validate([](DepthNoiseConfig& c) { c.grazing_dropout_max = 1.5; }),
            "grazing_dropout_max = 1.5, must be in [0, 1]");
  EXPECT_EQ(validate([](DepthNoiseConfig& c) { c.edge_dropout = std::nan(""); }),
            "edge_dropout = nan, must be in [0, 1]");
  EXPECT_EQ(validate([](DepthNoiseConfig& c) { c.edge_width_px = -1; }),
            "edge_width_px = -1, must be in [0, 64]");
  EXPECT_EQ(validate([](DepthNoiseConfig& c) { c.quant_subpixel = 0.0; }),
            "quant_subpixel = 0, must be finite and > 0");
  EXPECT_EQ(validate([](DepthNoiseConfig& c) { c.max_range_m = 0.1; }),
            "max_range_m = 0.1, must be > min_range_m (0.15)");
}

}  // namespace
}  // namespace stowsim::sim
