#pragma once
/// @file A seedable noise model for active-stereo / structured-light depth cameras.
///
/// Turns a clean rendered depth image into one that looks like a real RGB-D
/// sensor's at 0.3-0.8 m: depth-dependent axial noise, missing pixels at
/// grazing angles and at object edges, disparity-domain quantisation and a
/// working range. Depth images are CV_32FC1 in metres along the optical axis
/// of camera frame C (core/camera.h); 0 means "no return".
///
/// Determinism: every random draw comes from stowsim::CounterRng streams keyed
/// by the seed, one stream per term (so switching one term off leaves the draws
/// of the others unchanged); pixel (u, v) draws from its own fixed positions of
/// each stream. Row blocks run in parallel (cv::parallel_for_), but no draw
/// depends on the order or the thread count: the same depth, intrinsics,
/// config and seed give a bit-identical image on every run.

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/option_checks.h"

namespace stowsim::sim {

/// Parameters of ApplyDepthNoise(). The defaults resemble a structured-light /
/// active-stereo camera (Kinect v1, RealSense D4xx class) at 0.3-0.8 m with the
/// default 640x480, fx = 525 px intrinsics. Each term can be switched off:
/// sigma_base = sigma_quadratic = 0 (axial), grazing_dropout_max = 0 (grazing),
/// edge_dropout = 0 (edges), quantize = false (quantisation).
struct DepthNoiseConfig {
  /// false: "noise-free mode", ApplyDepthNoise returns a deep copy of its input.
  bool enabled = true;

  // 1. Axial noise, Nguyen, Izadi & Lovell 2012 (Kinect):
  //    z' = z + N(0, sigma(z)),  sigma(z) = sigma_base + sigma_quadratic * (z - sigma_z0)^2,
  //    with z the clean depth. Defaults give sigma(0.5 m) = 1.22 mm, sigma(0.8 m) = 1.50 mm.
  double sigma_base = 0.0012;       ///< [m] standard deviation at z = sigma_z0, >= 0
  double sigma_quadratic = 0.0019;  ///< [m/m^2] growth of sigma away from sigma_z0, >= 0
  double sigma_z0 = 0.4;            ///< [m] depth of least noise, >= 0

  // 2. Grazing-angle dropout. The angle theta is between the surface normal
  //    (from central differences of back-projected neighbours) and the viewing
  //    ray; the drop probability is 0 up to grazing_start_deg and rises linearly
  //    to grazing_dropout_max at 90 degrees.
  double grazing_start_deg = 70.0;   ///< [deg] in [0, 90)
  double grazing_dropout_max = 0.9;  ///< [probability] at theta = 90 deg, in [0, 1]

  // 3. Edge dropout. A pixel is an edge pixel when one of its 4-neighbours
  //    (inside the image) has no return or differs from it by more than
  //    edge_jump_m; the edge mask is dilated by edge_width_px (square kernel)
  //    and each pixel in it is dropped with probability edge_dropout.
  double edge_jump_m = 0.01;  ///< [m] depth jump that counts as an edge, > 0
  double edge_dropout = 0.5;  ///< [probability] per edge pixel, in [0, 1]
  int edge_width_px = 1;      ///< [px] dilation radius of the edge mask, in [0, 64]

  // 4. Stereo quantisation in disparity: d = quant_bf / z,
  //    d_q = round(d / quant_subpixel) * quant_subpixel, z_q = quant_bf / d_q.
  bool quantize = true;
  /// [px * m] baseline times focal length; the default is 0.075 m * 525 px and
  /// should be scaled with fx for other intrinsics. > 0
  double quant_bf = 0.075 * 525.0;
  double quant_subpixel = 1.0 / 8.0;  ///< [px] disparity step, > 0

  // 5. Working range, applied to the noisy (and quantised) depth: values
  //    outside [min_range_m, max_range_m] become 0.
  double min_range_m = 0.15;  ///< [m] >= 0
  double max_range_m = 3.0;   ///< [m] > min_range_m
};

/// The rules every field of `config` breaks (NaN fails every rule), e.g.
/// "sigma_base = -0.001, must be >= 0"; none for a valid config.
OptionChecks CheckDepthNoiseConfig(const DepthNoiseConfig& config);

/// Returns a noisy copy of `depth` (CV_32FC1, metres along the optical axis
/// of C, 0 = no return) as seen by the camera `intrinsics`. Non-finite or
/// non-positive input pixels count as no return and come out 0. Normals and
/// the edge/grazing masks are computed from the clean input; the terms are
/// applied per pixel as axial noise, quantisation, range, then dropout.
/// With config.enabled = false returns depth.clone() unchanged.
///
/// Throws std::invalid_argument if `depth` is not CV_32FC1 or its size is not
/// intrinsics.width x intrinsics.height (the message names both sizes), if
/// fx or fy is not positive, or if CheckDepthNoiseConfig(config) finds a violation.
cv::Mat ApplyDepthNoise(const cv::Mat& depth, const CameraIntrinsics& intrinsics,
                        const DepthNoiseConfig& config, uint64_t seed);

}  // namespace stowsim::sim
