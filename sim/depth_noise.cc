#include "sim/depth_noise.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "core/counter_rng.h"
#include "core/rng.h"

namespace stowsim::sim {
namespace {

// One CounterRng stream per term (keys from Rng::DeriveSeed), so that turning
// one term off leaves the draws of the others as they were.
constexpr uint64_t kAxialStream = 1;
constexpr uint64_t kGrazingStream = 2;
constexpr uint64_t kEdgeStream = 3;
// Pixel i = v * cols + u owns positions [i, i + 1) * kDrawsPerPixel of each
// stream; the ziggurat uses more than one only with probability ~1 %, so more
// than 256 never happens in practice.
constexpr uint64_t kDrawsPerPixel = 256;
// Rows per unit of parallel work.
constexpr int kRowsPerBlock = 8;

constexpr double kDegPerRad = 180.0 / M_PI;

std::string SizeString(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

bool IsReturn(float z) { return std::isfinite(z) && z > 0.0f; }

// 1 where a pixel with a return has a 4-neighbour (inside the image) with no
// return or with a depth differing by more than jump_m, dilated by width_px.
cv::Mat EdgeMask(const cv::Mat& depth, double jump_m, int width_px) {
  const int rows = depth.rows, cols = depth.cols;
  cv::Mat mask(rows, cols, CV_8UC1, cv::Scalar(0));
  const auto is_jump = [jump_m](float z, float zn) {
    return !IsReturn(zn) || std::abs(static_cast<double>(zn) - z) > jump_m;
  };
  // The same test without branches, for the vectorised interior loop:
  // 1 - (zn has a return and |zn - z| <= jump_m).
  const auto jump_flag = [jump_m](double z, float zn) {
    return 1 - ((zn > 0.0f) & (zn <= std::numeric_limits<float>::max()) &
                (std::abs(static_cast<double>(zn) - z) <= jump_m));
  };
  for (int v = 0; v < rows; ++v) {
    const float* row = depth.ptr<float>(v);
    const float* up = v > 0 ? depth.ptr<float>(v - 1) : nullptr;
    const float* down = v + 1 < rows ? depth.ptr<float>(v + 1) : nullptr;
    uint8_t* out = mask.ptr<uint8_t>(v);
    const auto general = [&](int u) {
      const float z = row[u];
      if (!IsReturn(z)) return;
      const bool edge =
          (u > 0 && is_jump(z, row[u - 1])) || (u + 1 < cols && is_jump(z, row[u + 1])) ||
          (up != nullptr && is_jump(z, up[u])) || (down != nullptr && is_jump(z, down[u]));
      out[u] = edge ? 1 : 0;
    };
    if (up == nullptr || down == nullptr || cols < 3) {
      for (int u = 0; u < cols; ++u) general(u);
      continue;
    }
    general(0);
    for (int u = 1; u + 1 < cols; ++u) {
      const float zf = row[u];
      const double z = zf;
      const int has_return = (zf > 0.0f) & (zf <= std::numeric_limits<float>::max());
      const int jump = jump_flag(z, row[u - 1]) | jump_flag(z, row[u + 1]) | jump_flag(z, up[u]) |
                       jump_flag(z, down[u]);
      out[u] = static_cast<uint8_t>(has_return & jump);
    }
    general(cols - 1);
  }
  if (width_px > 0) {
    const cv::Mat kernel =
        cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * width_px + 1, 2 * width_px + 1));
    cv::dilate(mask, mask, kernel);
  }
  return mask;
}

// The two samples along one image axis whose back-projected points p = z * ray
// span the surface tangent t = p_b - p_a.
struct TangentSamples {
  double z_a, z_b;         // depths of the two samples [m]
  int offset_a, offset_b;  // their offsets from the centre pixel (-1, 0 or +1)
};

// Central difference (prev, next) unless the second difference exceeds jump_m
// (a depth discontinuity); then the one-sided difference with the smaller depth
// change, so that a pixel beside a step takes the normal of its own surface.
// Returns false when no neighbour along the axis has a return.
inline bool ChooseTangent(float z, float z_prev, bool has_prev, float z_next, bool has_next,
                          double jump_m, TangentSamples* samples) {
  has_prev = has_prev && IsReturn(z_prev);
  has_next = has_next && IsReturn(z_next);
  if (!has_prev && !has_next) return false;
  if (has_prev && has_next) {
    const double second = static_cast<double>(z_next) - 2.0 * z + z_prev;
    if (std::abs(second) <= jump_m) {
      *samples = {z_prev, z_next, -1, 1};
      return true;
    }
    if (std::abs(static_cast<double>(z_next) - z) < std::abs(static_cast<double>(z) - z_prev)) {
      has_prev = false;
    } else {
      has_next = false;
    }
  }
  if (has_next) {
    *samples = {z, z_next, 0, 1};
  } else {
    *samples = {z_prev, z, -1, 0};
  }
  return true;
}

// What every row of ApplyDepthNoise reads.
struct NoiseContext {
  const cv::Mat& depth;
  const DepthNoiseConfig& config;
  std::vector<double> ray_x;  // x/z of the ray through each column
  std::vector<double> ray_y;  // y/z of the ray through each row
  cv::Mat edge_mask;          // CV_8UC1, all 0 when edge dropout is off
  double cos2_start;          // cos^2(grazing_start_deg)
  double grazing_slope;       // drop probability per degree beyond the start
  // QuantisedDepth(config, k) for k in [quant_k_min, quant_k_min + size); a k
  // outside the table gives 0 (out of range) unless the table is empty.
  int64_t quant_k_min;
  std::vector<float> quant_levels;
  uint64_t axial_key, grazing_key, edge_key;  // CounterRng keys of the terms
};

// The output depth for disparity step count k: quant_bf / (k * quant_subpixel)
// if that lies in the working range, else 0.
float QuantisedDepth(const DepthNoiseConfig& c, int64_t k) {
  if (k <= 0) return 0.0f;
  const double z = c.quant_bf / (static_cast<double>(k) * c.quant_subpixel);
  return z >= c.min_range_m && z <= c.max_range_m ? static_cast<float>(z) : 0.0f;
}

// Most quantised depths are looked up in a table of the levels in range.
constexpr int64_t kMaxQuantLevels = 1 << 16;

// The drop probability at view angle theta = acos(cos_theta).
double GrazingProbabilityFromCos(const NoiseContext& ctx, double cos_theta) {
  const double theta_deg = std::acos(std::min(cos_theta, 1.0)) * kDegPerRad;
  return std::clamp((theta_deg - ctx.config.grazing_start_deg) * ctx.grazing_slope, 0.0,
                    ctx.config.grazing_dropout_max);
}

// Probability of a grazing-angle dropout at pixel (u, v), which has a return.
double GrazingDropProbability(const NoiseContext& ctx, int u, int v) {
  const cv::Mat& depth = ctx.depth;
  const float* row = depth.ptr<float>(v);
  const float z = row[u];
  const int cols = depth.cols, rows = depth.rows;
  TangentSamples su, sv;
  if (!ChooseTangent(z, u > 0 ? row[u - 1] : 0.0f, u > 0, u + 1 < cols ? row[u + 1] : 0.0f,
                     u + 1 < cols, ctx.config.edge_jump_m, &su) ||
      !ChooseTangent(z, v > 0 ? depth.ptr<float>(v - 1)[u] : 0.0f, v > 0,
                     v + 1 < rows ? depth.ptr<float>(v + 1)[u] : 0.0f, v + 1 < rows,
                     ctx.config.edge_jump_m, &sv)) {
    return 0.0;
  }
  // Tangents t = p_b - p_a of back-projected points p = z * (x, y, 1) in C,
  // the normal n = t_u x t_v and the viewing ray r = (x, y, 1).
  const double r_x = ctx.ray_x[u], r_y = ctx.ray_y[v];
  const double tu_x = su.z_b * ctx.ray_x[u + su.offset_b] - su.z_a * ctx.ray_x[u + su.offset_a];
  const double tu_y = (su.z_b - su.z_a) * r_y;
  const double tu_z = su.z_b - su.z_a;
  const double tv_x = (sv.z_b - sv.z_a) * r_x;
  const double tv_y = sv.z_b * ctx.ray_y[v + sv.offset_b] - sv.z_a * ctx.ray_y[v + sv.offset_a];
  const double tv_z = sv.z_b - sv.z_a;
  const double n_x = tu_y * tv_z - tu_z * tv_y;
  const double n_y = tu_z * tv_x - tu_x * tv_z;
  const double n_z = tu_x * tv_y - tu_y * tv_x;
  const double n_dot_r = n_x * r_x + n_y * r_y + n_z;
  const double n2_r2 = (n_x * n_x + n_y * n_y + n_z * n_z) * (r_x * r_x + r_y * r_y + 1.0);
  // cos^2(theta) = (n.r)^2 / (|n|^2 |r|^2); most pixels stop at this test.
  if (!(n2_r2 > 0.0) || n_dot_r * n_dot_r >= ctx.cos2_start * n2_r2) return 0.0;
  return GrazingProbabilityFromCos(ctx, std::abs(n_dot_r) / std::sqrt(n2_r2));
}

// What MarkGrazingCandidates() finds for each pixel of a row.
struct GrazingRow {
  explicit GrazingRow(int cols) : smooth(cols, 1), cos2(cols, -1.0) {}
  // 1: the pixel takes the central-difference normal; 0: it needs the general
  // GrazingDropProbability() (border, step or hole).
  std::vector<uint8_t> smooth;
  // Where smooth: cos^2(theta) of that normal if theta is beyond
  // grazing_start_deg, else -1 (p = 0).
  std::vector<double> cos2;
};

// Sorts the pixels of row v: an interior pixel whose four neighbours have
// returns and whose second differences are within edge_jump_m takes the
// central-difference normal, computed here with GrazingDropProbability's
// arithmetic but without its branches (so that the loop vectorises).
void MarkGrazingCandidates(const NoiseContext& ctx, int v, GrazingRow* grazing) {
  const cv::Mat& depth = ctx.depth;
  const int cols = depth.cols;
  uint8_t* smooth_out = grazing->smooth.data();
  double* cos2 = grazing->cos2.data();
  std::fill(smooth_out, smooth_out + cols, uint8_t{0});
  if (v == 0 || v + 1 >= depth.rows || cols < 3) return;
  const float* row = depth.ptr<float>(v);
  const float* up = depth.ptr<float>(v - 1);
  const float* down = depth.ptr<float>(v + 1);
  const double* ray_x = ctx.ray_x.data();
  const double r_y = ctx.ray_y[v], ry_up = ctx.ray_y[v - 1], ry_down = ctx.ray_y[v + 1];
  const double jump = ctx.config.edge_jump_m, cos2_start = ctx.cos2_start;
  const auto is_return = [](float z) {
    return (z > 0.0f) & (z <= std::numeric_limits<float>::max());
  };
  for (int u = 1; u + 1 < cols; ++u) {
    const float zf = row[u], zlf = row[u - 1], zrf = row[u + 1], zuf = up[u], zdf = down[u];
    const double z = zf, zl = zlf, zr = zrf, zu = zuf, zd = zdf;
    const int smooth = is_return(zlf) & is_return(zrf) & is_return(zuf) & is_return(zdf) &
                       (std::abs(zr - 2.0 * z + zl) <= jump) &
                       (std::abs(zd - 2.0 * z + zu) <= jump);
    const double r_x = ray_x[u];
    const double tu_x = zr * ray_x[u + 1] - zl * ray_x[u - 1];
    const double tu_y = (zr - zl) * r_y;
    const double tu_z = zr - zl;
    const double tv_x = (zd - zu) * r_x;
    const double tv_y = zd * ry_down - zu * ry_up;
    const double tv_z = zd - zu;
    const double n_x = tu_y * tv_z - tu_z * tv_y;
    const double n_y = tu_z * tv_x - tu_x * tv_z;
    const double n_z = tu_x * tv_y - tu_y * tv_x;
    const double n_dot_r = n_x * r_x + n_y * r_y + n_z;
    const double n2_r2 = (n_x * n_x + n_y * n_y + n_z * n_z) * (r_x * r_x + r_y * r_y + 1.0);
    // n2_r2 = 0 (no normal) gives NaN, which fails the test like theta = 0.
    const double ratio = n_dot_r * n_dot_r / n2_r2;
    cos2[u] = ratio < cos2_start ? ratio : -1.0;
    smooth_out[u] = static_cast<uint8_t>(smooth);
  }
}

// Applies the model to row v. Each pixel draws from its own positions of the
// term streams (kDrawsPerPixel per pixel), so no draw depends on another
// pixel's and a dropped pixel need not draw its axial noise.
template <bool kAxial, bool kQuantize>
void NoiseRow(const NoiseContext& ctx, int v, const GrazingRow& grazing, float* out_row) {
  const DepthNoiseConfig& c = ctx.config;
  const int cols = ctx.depth.cols;
  const float* row = ctx.depth.ptr<float>(v);
  const uint8_t* edge_row = ctx.edge_mask.ptr<uint8_t>(v);
  const double bf_over_step = c.quant_bf / c.quant_subpixel;
  const uint64_t first_pixel = static_cast<uint64_t>(v) * static_cast<uint64_t>(cols);
  for (int u = 0; u < cols; ++u) {
    const float z = row[u];
    if (!IsReturn(z)) {
      out_row[u] = 0.0f;
      continue;
    }
    const uint64_t first_draw = (first_pixel + static_cast<uint64_t>(u)) * kDrawsPerPixel;
    // Dropout decisions come from the clean geometry.
    double p = 0.0;
    if (grazing.smooth[u] == 0) {
      p = GrazingDropProbability(ctx, u, v);
    } else if (grazing.cos2[u] >= 0.0) {
      p = GrazingProbabilityFromCos(ctx, std::sqrt(grazing.cos2[u]));
    }
    bool drop = p > 0.0 && CounterRng(ctx.grazing_key, first_draw).Bernoulli(p);
    if (edge_row[u] != 0 && CounterRng(ctx.edge_key, first_draw).Bernoulli(c.edge_dropout)) {
      drop = true;
    }
    if (drop) {
      out_row[u] = 0.0f;
      continue;
    }

    double z_out = z;
    if constexpr (kAxial) {
      const double dz = z - c.sigma_z0;
      z_out += (c.sigma_base + c.sigma_quadratic * dz * dz) *
               CounterRng(ctx.axial_key, first_draw).Normal();
    }
    if constexpr (kQuantize) {
      // k = round(d / quant_subpixel) with d = quant_bf / z. A depth so small
      // that k passes 2^52 (where the int64 cast could overflow) is out of
      // any working range.
      const double steps = z_out > 0.0 ? bf_over_step / z_out : 0.0;
      float z_q = 0.0f;
      if (steps > 0.0 && steps < 0x1.0p52) {
        const int64_t k = static_cast<int64_t>(steps + 0.5);
        if (ctx.quant_levels.empty()) {
          z_q = QuantisedDepth(c, k);
        } else if (k >= ctx.quant_k_min &&
                   k - ctx.quant_k_min < static_cast<int64_t>(ctx.quant_levels.size())) {
          z_q = ctx.quant_levels[k - ctx.quant_k_min];
        }
      }
      out_row[u] = z_q;
    } else {
      out_row[u] =
          z_out >= c.min_range_m && z_out <= c.max_range_m ? static_cast<float>(z_out) : 0.0f;
    }
  }
}

}  // namespace

OptionChecks CheckDepthNoiseConfig(const DepthNoiseConfig& c) {
  // Every comparison is written so that NaN fails it.
  OptionChecks checks;
  if (checks.AtLeast("sigma_base", c.sigma_base, 0)) {
    checks.Require(std::isfinite(c.sigma_base), "sigma_base", c.sigma_base, "must be finite");
  }
  if (checks.AtLeast("sigma_quadratic", c.sigma_quadratic, 0)) {
    checks.Require(std::isfinite(c.sigma_quadratic), "sigma_quadratic", c.sigma_quadratic,
                   "must be finite");
  }
  checks.Require(c.sigma_z0 >= 0.0 && std::isfinite(c.sigma_z0), "sigma_z0", c.sigma_z0,
                 "must be finite and >= 0");
  checks.Require(c.grazing_start_deg >= 0.0 && c.grazing_start_deg < 90.0, "grazing_start_deg",
                 c.grazing_start_deg, "must be in [0, 90)");
  checks.InRange("grazing_dropout_max", c.grazing_dropout_max, 0, 1);
  checks.Above("edge_jump_m", c.edge_jump_m, 0);
  checks.InRange("edge_dropout", c.edge_dropout, 0, 1);
  checks.Require(c.edge_width_px >= 0 && c.edge_width_px <= 64, "edge_width_px", c.edge_width_px,
                 "must be in [0, 64]");
  checks.Require(c.quant_bf > 0.0 && std::isfinite(c.quant_bf), "quant_bf", c.quant_bf,
                 "must be finite and > 0");
  checks.Require(c.quant_subpixel > 0.0 && std::isfinite(c.quant_subpixel), "quant_subpixel",
                 c.quant_subpixel, "must be finite and > 0");
  checks.AtLeast("min_range_m", c.min_range_m, 0);
  if (!(c.max_range_m > c.min_range_m)) {
    checks.Add("max_range_m", c.max_range_m,
               "must be > min_range_m (" + NumberText(c.min_range_m) + ")");
  }
  return checks;
}

cv::Mat ApplyDepthNoise(const cv::Mat& depth, const CameraIntrinsics& intrinsics,
                        const DepthNoiseConfig& config, uint64_t seed) {
  const std::string sizes = "depth image is " + SizeString(depth.cols, depth.rows) +
                            ", intrinsics are " + SizeString(intrinsics.width, intrinsics.height) +
                            " (width x height)";
  if (depth.type() != CV_32FC1) {
    throw std::invalid_argument("ApplyDepthNoise: depth image type is " +
                                cv::typeToString(depth.type()) + ", must be CV_32FC1; " + sizes);
  }
  if (depth.cols != intrinsics.width || depth.rows != intrinsics.height) {
    throw std::invalid_argument("ApplyDepthNoise: depth image size must match intrinsics; " +
                                sizes);
  }
  if (!(intrinsics.fx > 0.0) || !(intrinsics.fy > 0.0)) {
    std::ostringstream out;
    out << "ApplyDepthNoise: intrinsics.fx = " << intrinsics.fx
        << ", intrinsics.fy = " << intrinsics.fy << ", must both be > 0";
    throw std::invalid_argument(out.str());
  }
  CheckDepthNoiseConfig(config).ThrowInvalidArgumentIfAny("DepthNoiseConfig");
  if (!config.enabled) return depth.clone();

  const int rows = depth.rows, cols = depth.cols;
  cv::Mat out(rows, cols, CV_32FC1);
  if (rows == 0 || cols == 0) return out;

  NoiseContext ctx{depth, config, {}, {}, cv::Mat(), 0.0, 0.0, 0, {}, 0, 0, 0};
  ctx.ray_x.resize(cols);
  ctx.ray_y.resize(rows);
  for (int u = 0; u < cols; ++u) ctx.ray_x[u] = (u - intrinsics.cx) / intrinsics.fx;
  for (int v = 0; v < rows; ++v) ctx.ray_y[v] = (v - intrinsics.cy) / intrinsics.fy;
  const double cos_start = std::cos(config.grazing_start_deg / kDegPerRad);
  ctx.cos2_start = cos_start * cos_start;
  ctx.grazing_slope = config.grazing_dropout_max / (90.0 - config.grazing_start_deg);
  if (config.quantize) {
    // Levels k whose depth can lie in [min_range_m, max_range_m].
    const double bf_over_step = config.quant_bf / config.quant_subpixel;
    const double k_lo = std::max(1.0, std::floor(bf_over_step / config.max_range_m));
    const double k_hi = config.min_range_m > 0.0 ? std::ceil(bf_over_step / config.min_range_m)
                                                 : std::numeric_limits<double>::infinity();
    if (k_hi - k_lo < kMaxQuantLevels) {
      ctx.quant_k_min = static_cast<int64_t>(k_lo);
      ctx.quant_levels.resize(static_cast<size_t>(k_hi - k_lo) + 1);
      for (size_t i = 0; i < ctx.quant_levels.size(); ++i) {
        ctx.quant_levels[i] = QuantisedDepth(config, ctx.quant_k_min + static_cast<int64_t>(i));
      }
    }
  }
  ctx.edge_mask = config.edge_dropout > 0.0
                      ? EdgeMask(depth, config.edge_jump_m, config.edge_width_px)
                      : cv::Mat(rows, cols, CV_8UC1, cv::Scalar(0));
  ctx.axial_key = Rng::DeriveSeed(seed, kAxialStream);
  ctx.grazing_key = Rng::DeriveSeed(seed, kGrazingStream);
  ctx.edge_key = Rng::DeriveSeed(seed, kEdgeStream);

  const bool axial = config.sigma_base > 0.0 || config.sigma_quadratic > 0.0;
  const auto noise_row = axial
                             ? (config.quantize ? &NoiseRow<true, true> : &NoiseRow<true, false>)
                             : (config.quantize ? &NoiseRow<false, true> : &NoiseRow<false, false>);
  // Every pixel's draws sit at fixed positions of the term streams, so the
  // result does not depend on how the blocks are spread over threads.
  const int blocks = (rows + kRowsPerBlock - 1) / kRowsPerBlock;
  cv::parallel_for_(cv::Range(0, blocks), [&](const cv::Range& range) {
    GrazingRow grazing(cols);
    for (int b = range.start; b < range.end; ++b) {
      for (int v = b * kRowsPerBlock; v < std::min(rows, (b + 1) * kRowsPerBlock); ++v) {
        if (config.grazing_dropout_max > 0.0) MarkGrazingCandidates(ctx, v, &grazing);
        noise_row(ctx, v, grazing, out.ptr<float>(v));
      }
    }
  });
  return out;
}

}  // namespace stowsim::sim
