#include "perception/segmentation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <stdexcept>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "core/pod_geometry.h"
#include "core/rng.h"

namespace stowsim::perception {
namespace {

// Rng streams, one per stage, so switching one stage off leaves the others' draws unchanged.
constexpr uint64_t kMergeStream = 1;
constexpr uint64_t kSplitStream = 2;
constexpr uint64_t kBoundaryStream = 3;
constexpr int kMaxBoundaryPx = 64;

bool IsObject(int id) { return id >= kFirstItemId; }

std::string SizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

bool HasPngSignature(const std::string& path) {
  static constexpr std::array<unsigned char, 8> kSignature = {0x89, 'P',  'N',  'G',
                                                              '\r', '\n', 0x1a, '\n'};
  std::ifstream in(path, std::ios::binary);
  std::array<char, 8> head{};
  if (!in.read(head.data(), head.size())) return false;
  return std::equal(kSignature.begin(), kSignature.end(), head.begin(),
                    [](unsigned char a, char b) { return a == static_cast<unsigned char>(b); });
}

/// Pixel indices (v * cols + u) of every object id present, in increasing id order.
std::map<int, std::vector<int>> ObjectPixels(const cv::Mat& mask) {
  std::map<int, std::vector<int>> pixels;
  for (int v = 0; v < mask.rows; ++v) {
    const uint8_t* row = mask.ptr<uint8_t>(v);
    for (int u = 0; u < mask.cols; ++u) {
      if (IsObject(row[u])) pixels[row[u]].push_back(v * mask.cols + u);
    }
  }
  return pixels;
}

void MergeObjects(cv::Mat* mask, double probability, Rng& rng) {
  const cv::Mat& m = *mask;
  // Which objects touch (4-connected), as sets of neighbour ids.
  std::map<int, std::set<int>> touching;
  for (int v = 0; v < m.rows; ++v) {
    const uint8_t* row = m.ptr<uint8_t>(v);
    const uint8_t* below = v + 1 < m.rows ? m.ptr<uint8_t>(v + 1) : nullptr;
    for (int u = 0; u < m.cols; ++u) {
      const int a = row[u];
      if (!IsObject(a)) continue;
      touching[a];
      const int right = u + 1 < m.cols ? row[u + 1] : 0;
      const int down = below != nullptr ? below[u] : 0;
      for (const int b : {right, down}) {
        if (IsObject(b) && b != a) {
          touching[a].insert(b);
          touching[b].insert(a);
        }
      }
    }
  }
  std::array<int, 256> parent{};
  std::iota(parent.begin(), parent.end(), 0);
  const auto root = [&](int a) {
    while (parent[a] != a) a = parent[a];
    return a;
  };
  bool merged = false;
  for (const auto& [id, neighbours] : touching) {
    if (!rng.Bernoulli(probability)) continue;
    const int self = root(id);
    std::vector<int> targets;
    for (const int b : neighbours) {
      const int r = root(b);
      if (r != self && std::find(targets.begin(), targets.end(), r) == targets.end()) {
        targets.push_back(r);
      }
    }
    if (targets.empty()) continue;
    std::sort(targets.begin(), targets.end());
    parent[self] = targets[rng.UniformInt(0, static_cast<int64_t>(targets.size()) - 1)];
    merged = true;
  }
  if (!merged) return;
  for (int v = 0; v < mask->rows; ++v) {
    uint8_t* row = mask->ptr<uint8_t>(v);
    for (int u = 0; u < mask->cols; ++u) {
      if (IsObject(row[u])) row[u] = static_cast<uint8_t>(root(row[u]));
    }
  }
}

void SplitObjects(cv::Mat* mask, double probability, Rng& rng) {
  const std::map<int, std::vector<int>> objects = ObjectPixels(*mask);
  std::array<bool, 256> in_use{};
  for (int v = 0; v < mask->rows; ++v) {
    const uint8_t* row = mask->ptr<uint8_t>(v);
    for (int u = 0; u < mask->cols; ++u) in_use[row[u]] = true;
  }
  uint8_t* data = mask->ptr<uint8_t>(0);  // continuous: ApplyMaskNoise works on a clone
  const int cols = mask->cols;
  for (const auto& [id, pixels] : objects) {
    if (!rng.Bernoulli(probability)) continue;
    const double theta = rng.Uniform(0.0, M_PI);
    int fresh = kFirstItemId;
    while (fresh < 256 && in_use[fresh]) ++fresh;
    if (fresh >= 256) continue;
    double cu = 0, cv = 0;
    for (const int p : pixels) {
      cu += p % cols;
      cv += p / cols;
    }
    cu /= pixels.size();
    cv /= pixels.size();
    const double c = std::cos(theta), s = std::sin(theta);
    std::vector<int> second;
    for (const int p : pixels) {
      if ((p % cols - cu) * c + (p / cols - cv) * s > 0) second.push_back(p);
    }
    if (second.empty() || second.size() == pixels.size()) continue;
    for (const int p : second) data[p] = static_cast<uint8_t>(fresh);
    in_use[fresh] = true;
  }
}

/// A rectangle around `pixels` grown by `margin`, clipped to the image.
cv::Rect GrownBounds(const std::vector<int>& pixels, int cols, int rows, int margin) {
  int u0 = cols, v0 = rows, u1 = -1, v1 = -1;
  for (const int p : pixels) {
    u0 = std::min(u0, p % cols);
    u1 = std::max(u1, p % cols);
    v0 = std::min(v0, p / cols);
    v1 = std::max(v1, p / cols);
  }
  u0 = std::max(0, u0 - margin);
  v0 = std::max(0, v0 - margin);
  u1 = std::min(cols - 1, u1 + margin);
  v1 = std::min(rows - 1, v1 + margin);
  return cv::Rect(u0, v0, u1 - u0 + 1, v1 - v0 + 1);
}

/// Exact Euclidean distance (px) from every non-zero pixel of `binary` to the
/// nearest zero pixel; pixels outside the image do not count as zero.
cv::Mat DistanceToZero(const cv::Mat& binary) {
  cv::Mat dist;
  cv::distanceTransform(binary, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  return dist;
}

void MoveBoundaries(cv::Mat* mask, int boundary_px, Rng& rng) {
  const cv::Mat original = mask->clone();
  const std::map<int, std::vector<int>> objects = ObjectPixels(original);
  // Signed shift per object: > 0 dilates, < 0 erodes.
  std::array<int, 256> shift{};
  for (const auto& [id, pixels] : objects) {
    const int magnitude = static_cast<int>(rng.UniformInt(1, boundary_px));
    shift[id] = rng.Bernoulli(0.5) ? magnitude : -magnitude;
  }
  const int rows = original.rows, cols = original.cols;

  // Erosion: a pixel within |shift| of the outside takes the nearest outside id.
  for (const auto& [id, pixels] : objects) {
    if (shift[id] >= 0) continue;
    const int r = -shift[id];
    const cv::Rect box = GrownBounds(pixels, cols, rows, r + 1);
    const cv::Mat roi = original(box);
    const cv::Mat dist = DistanceToZero(roi == id);
    for (int y = 0; y < box.height; ++y) {
      for (int x = 0; x < box.width; ++x) {
        if (roi.at<uint8_t>(y, x) != id || dist.at<float>(y, x) > r + 1e-4f) continue;
        // The nearest pixel of another id (first in raster order on ties).
        int best = std::numeric_limits<int>::max(), label = id;
        for (int dy = -r; dy <= r; ++dy) {
          for (int dx = -r; dx <= r; ++dx) {
            const int yy = y + dy, xx = x + dx;
            if (yy < 0 || xx < 0 || yy >= box.height || xx >= box.width) continue;
            const int d2 = dx * dx + dy * dy;
            if (d2 < best && d2 <= r * r && roi.at<uint8_t>(yy, xx) != id) {
              best = d2;
              label = roi.at<uint8_t>(yy, xx);
            }
          }
        }
        mask->at<uint8_t>(box.y + y, box.x + x) = static_cast<uint8_t>(label);
      }
    }
  }

  // Dilation: claims on pixels of non-dilating ids within the shift; the nearest claim wins.
  cv::Mat claim_dist(rows, cols, CV_32F, cv::Scalar(std::numeric_limits<float>::infinity()));
  cv::Mat claim_id(rows, cols, CV_8U, cv::Scalar(0));
  for (const auto& [id, pixels] : objects) {
    if (shift[id] <= 0) continue;
    const int r = shift[id];
    const cv::Rect box = GrownBounds(pixels, cols, rows, r + 1);
    const cv::Mat roi = original(box);
    const cv::Mat dist = DistanceToZero(roi != id);
    for (int y = 0; y < box.height; ++y) {
      for (int x = 0; x < box.width; ++x) {
        const int current = roi.at<uint8_t>(y, x);
        const float d = dist.at<float>(y, x);
        if (current == id || shift[current] > 0 || d > r + 1e-4f) continue;
        float& best = claim_dist.at<float>(box.y + y, box.x + x);
        if (d < best) {  // objects come in increasing id order: the lower id wins ties
          best = d;
          claim_id.at<uint8_t>(box.y + y, box.x + x) = static_cast<uint8_t>(id);
        }
      }
    }
  }
  for (int v = 0; v < rows; ++v) {
    for (int u = 0; u < cols; ++u) {
      const uint8_t id = claim_id.at<uint8_t>(v, u);
      if (id != 0) mask->at<uint8_t>(v, u) = id;
    }
  }
}

}  // namespace

cv::Mat LoadMaskImage(const std::string& path, const CameraIntrinsics& k) {
  if (!HasPngSignature(path)) {
    ThrowInputError(path, "mask", "unreadable or not a PNG",
                    "must be an 8-bit single-channel PNG of instance ids");
  }
  const cv::Mat mask = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (mask.empty()) {
    ThrowInputError(path, "mask", "undecodable", "must be an 8-bit single-channel PNG");
  }
  if (mask.type() != CV_8UC1) {
    ThrowInputError(path, "mask.type", cv::typeToString(mask.type()),
                    "must be CV_8UC1 (8-bit single-channel)");
  }
  if (mask.cols != k.width || mask.rows != k.height) {
    ThrowInputError(path, "mask", SizeText(mask.cols, mask.rows),
                    "must match the intrinsics " + SizeText(k.width, k.height));
  }
  for (int v = 0; v < mask.rows; ++v) {
    const uint8_t* row = mask.ptr<uint8_t>(v);
    for (int u = 0; u < mask.cols; ++u) {
      if (row[u] > kMaskLip && row[u] < kFirstItemId) {
        ThrowInputError(path, "mask(" + std::to_string(u) + ", " + std::to_string(v) + ")",
                        std::to_string(row[u]),
                        "must be 0 (background), 1..5 (walls), 6 (lip) or >= 10 (objects)");
      }
    }
  }
  return mask;
}

OptionChecks CheckMaskNoise(const MaskNoise& noise) {
  OptionChecks checks;
  checks.Require(noise.boundary_px >= 0 && noise.boundary_px <= kMaxBoundaryPx, "boundary_px",
                 noise.boundary_px, "must be in [0, " + std::to_string(kMaxBoundaryPx) + "]");
  checks.InRange("merge_probability", noise.merge_probability, 0, 1);
  checks.InRange("split_probability", noise.split_probability, 0, 1);
  return checks;
}

cv::Mat ApplyMaskNoise(const cv::Mat& mask, const MaskNoise& noise, uint64_t seed) {
  if (mask.type() != CV_8UC1 || mask.empty()) {
    throw std::invalid_argument("ApplyMaskNoise: mask must be a non-empty CV_8UC1 image, got " +
                                cv::typeToString(mask.type()));
  }
  CheckMaskNoise(noise).ThrowInvalidArgumentIfAny("ApplyMaskNoise");
  cv::Mat out = mask.clone();
  if (noise.merge_probability > 0) {
    Rng rng(Rng::DeriveSeed(seed, kMergeStream));
    MergeObjects(&out, noise.merge_probability, rng);
  }
  if (noise.split_probability > 0) {
    Rng rng(Rng::DeriveSeed(seed, kSplitStream));
    SplitObjects(&out, noise.split_probability, rng);
  }
  if (noise.boundary_px > 0) {
    Rng rng(Rng::DeriveSeed(seed, kBoundaryStream));
    MoveBoundaries(&out, noise.boundary_px, rng);
  }
  return out;
}

cv::Mat GuardWallBoundaries(const cv::Mat& mask, int guard_px) {
  if (mask.type() != CV_8UC1 || mask.empty()) {
    throw std::invalid_argument(
        "GuardWallBoundaries: mask must be a non-empty CV_8UC1 image, got " +
        cv::typeToString(mask.type()));
  }
  if (guard_px < 0 || guard_px > kMaxBoundaryPx) {
    throw std::invalid_argument("GuardWallBoundaries: guard_px = " + std::to_string(guard_px) +
                                ", must be in [0, " + std::to_string(kMaxBoundaryPx) + "]");
  }
  cv::Mat out = mask.clone();
  if (guard_px == 0) return out;
  // Distance from every pixel to the nearest object pixel.
  const cv::Mat dist = DistanceToZero(mask < kFirstItemId);
  for (int v = 0; v < out.rows; ++v) {
    uint8_t* row = out.ptr<uint8_t>(v);
    const float* d = dist.ptr<float>(v);
    for (int u = 0; u < out.cols; ++u) {
      if (row[u] >= 1 && row[u] <= kNumWallFaces && d[u] <= guard_px + 1e-4f) {
        row[u] = kMaskBackground;
      }
    }
  }
  return out;
}

cv::Mat SegmentByGeometry(const cv::Mat& depth, const CameraIntrinsics& k,
                          const Eigen::Isometry3d& X_BC, const PodGeometry& pod,
                          const GeometrySegmentation& o) {
  if (depth.type() != CV_32FC1 || depth.cols != k.width || depth.rows != k.height) {
    throw std::invalid_argument(
        "SegmentByGeometry: depth must be CV_32FC1 of the intrinsics' size");
  }
  const int w = depth.cols, h = depth.rows;
  const double w2 = pod.width / 2, band = o.wall_band;
  cv::Mat mask(h, w, CV_8UC1, cv::Scalar(0));
  cv::Mat object(h, w, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const float d = depth.at<float>(v, u);
      if (!(d > 0) || !std::isfinite(d)) continue;
      const Eigen::Vector3d p = X_BC * (static_cast<double>(d) * k.Ray(u, v));
      uint8_t id = 0;
      if (p.x() >= -pod.lip_thickness - band && p.x() <= band && p.z() <= pod.lip_height + band) {
        id = kMaskLip;
      } else {
        // Distance inside each face's plane (negative beyond it).
        const std::array<double, kNumWallFaces> inside = {
            w2 - p.y(), p.y() + w2, pod.height - p.z(), p.z(), pod.depth - p.x()};
        int nearest = -1;
        for (int f = 0; f < kNumWallFaces; ++f) {
          if (inside[f] <= band && (nearest < 0 || inside[f] < inside[nearest])) nearest = f;
        }
        if (nearest >= 0) {
          id = static_cast<uint8_t>(1 + nearest);
        } else if (p.x() >= 0) {
          object.at<uint8_t>(v, u) = 1;
        }
      }
      mask.at<uint8_t>(v, u) = id;
    }
  }
  // 4-connected components of object pixels with depth steps below depth_step.
  std::vector<int> label(static_cast<size_t>(w) * h, -1);
  std::vector<std::vector<int>> components;
  std::vector<int> stack;
  for (int start = 0; start < w * h; ++start) {
    if (!object.data[start] || label[start] >= 0) continue;
    const int c = static_cast<int>(components.size());
    components.emplace_back();
    label[start] = c;
    stack.assign(1, start);
    while (!stack.empty()) {
      const int at = stack.back();
      stack.pop_back();
      components[c].push_back(at);
      const int u = at % w, v = at / w;
      const float d = depth.ptr<float>()[at];
      const int next[4][2] = {{u - 1, v}, {u + 1, v}, {u, v - 1}, {u, v + 1}};
      for (const auto& [nu, nv] : next) {
        if (nu < 0 || nv < 0 || nu >= w || nv >= h) continue;
        const int n = nv * w + nu;
        if (!object.data[n] || label[n] >= 0) continue;
        if (std::abs(depth.ptr<float>()[n] - d) >= o.depth_step) continue;
        label[n] = c;
        stack.push_back(n);
      }
    }
  }
  std::vector<int> order(components.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return components[a].size() > components[b].size(); });
  int next_id = kFirstItemId;
  for (int c : order) {
    if (static_cast<int>(components[c].size()) < o.min_pixels || next_id > 255) break;
    for (int at : components[c]) mask.data[at] = static_cast<uint8_t>(next_id);
    ++next_id;
  }
  return mask;
}

}  // namespace stowsim::perception
