/// @file Tests of sim/internal/gl_camera: the window-depth to metric-depth conversion.

#include "sim/internal/gl_camera.h"

#include <cstring>
#include <vector>

#include <gtest/gtest.h>

namespace stowsim::sim::internal {
namespace {

TEST(GlCameraTest, ArrayMetricDepthIsBitIdenticalToScalar) {
  const double near_m = 0.05, far_m = 5.0;
  std::vector<float> window;
  for (int i = 0; i <= 100000; ++i) window.push_back(static_cast<float>(i) / 100000.0f);
  window.push_back(1.5f);
  std::vector<float> metric = window;
  MetricDepthFromWindow(metric.data(), metric.size(), near_m, far_m);
  for (size_t i = 0; i < window.size(); ++i) {
    const float expected = MetricDepthFromWindow(window[i], near_m, far_m);
    ASSERT_EQ(std::memcmp(&metric[i], &expected, sizeof(float)), 0) << "window depth " << window[i];
  }
  EXPECT_EQ(metric.back(), 0.0f);  // d >= 1: nothing hit
}

TEST(GlCameraTest, WindowDepthZeroIsNearPlane) {
  EXPECT_FLOAT_EQ(MetricDepthFromWindow(0.0f, 0.05, 5.0), 0.05f);
}

}  // namespace
}  // namespace stowsim::sim::internal
