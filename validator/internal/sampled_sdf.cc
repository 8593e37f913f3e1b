#include "validator/internal/sampled_sdf.h"

#include <cassert>
#include <cmath>

namespace stowsim::validator::internal {

SampledSdf::SampledSdf(const TriangleMesh& mesh, SignMode mode, const Eigen::AlignedBox3d& region,
                       double spacing, double band)
    : mesh_(mesh, mode) {
  assert(spacing > 0);
  if (mesh_.num_triangles() == 0 || region.isEmpty()) return;
  empty_ = false;
  h_ = spacing;
  inv_h_ = 1 / spacing;
  lo_ = region.min();
  const Eigen::Vector3d size = region.sizes();
  const auto count = [&](double extent) {
    return std::max(2, static_cast<int>(std::ceil(extent / h_ - 1e-9)) + 1);
  };
  nx_ = count(size.x());
  ny_ = count(size.y());
  nz_ = count(size.z());
  hi_ = lo_ + h_ * Eigen::Vector3d(nx_ - 1, ny_ - 1, nz_ - 1);

  // Nodes: exact signed distance and gradient, each query warm-started from a
  // neighbour. Outside a closed solid, a node with no triangle closer than
  // `reach` (beyond the band by more than half a cell diagonal) only needs a
  // lower bound: it stores `reach`, and its cells are either beyond the band
  // (condition 3) or exact. Its sign is its scan predecessor's, h away: with
  // |SDF| >= reach > h at the node, no surface lies between them (1-Lipschitz).
  const double far = band + 0.5 * std::sqrt(3.0) * h_;
  const double reach = far + 1e-4;  // stays >= far once stored as float
  const bool bound_far = mode == SignMode::kClosed && reach > h_;
  const size_t num_nodes = static_cast<size_t>(nx_) * ny_ * nz_;
  value_.resize(num_nodes);
  hint_.resize(num_nodes);
  std::vector<Eigen::Vector3f> gradient(num_nodes);
  std::vector<uint8_t> bounded(num_nodes, 0);
  for (int k = 0; k < nz_; ++k) {
    for (int j = 0; j < ny_; ++j) {
      const int start_predecessor = j > 0 ? Node(0, j - 1, k) : (k > 0 ? Node(0, 0, k - 1) : -1);
      int hint = start_predecessor >= 0 ? hint_[start_predecessor] : -1;
      for (int i = 0; i < nx_; ++i) {
        const Eigen::Vector3d p = lo_ + h_ * Eigen::Vector3d(i, j, k);
        const int n = Node(i, j, k);
        const int predecessor = i > 0 ? Node(i - 1, j, k) : start_predecessor;
        MeshClosest c;
        if (bound_far) {
          c = mesh_.NearestWithin(p, hint, reach * reach);
          const bool outside =
              predecessor < 0 ? !mesh_.bounds().contains(p) : value_[predecessor] > 0;
          if (c.triangle < 0 && outside) {
            value_[n] = static_cast<float>(reach);
            hint_[n] = hint;
            bounded[n] = 1;
            continue;
          }
          if (c.triangle < 0) c = mesh_.Nearest(p, hint);  // deep inside: exact
        } else {
          c = mesh_.Nearest(p, hint);
        }
        const double sign = mesh_.Sign(p, c);
        value_[n] = static_cast<float>(sign * std::sqrt(c.sq_distance));
        hint_[n] = c.triangle;
        gradient[n] = mesh_.Gradient(p, c, sign).cast<float>();
        hint = c.triangle;
      }
    }
  }

  // Cells: interpolate where the corners say that is accurate (file comment).
  const int offset[8] = {
      0, 1, nx_, nx_ + 1, nx_ * ny_, nx_ * ny_ + 1, nx_ * ny_ + nx_, nx_ * ny_ + nx_ + 1};
  // Conditions (1) and (2) at the cell whose first corner is node n.
  const auto corners_agree = [&](int n) {
    double estimate = 0, trapezoid = 0;
    for (int axis = 0; axis < 3; ++axis) {
      const int bit = 1 << axis;
      double worst = 0;
      for (int c = 0; c < 8; ++c) {
        if (c & bit) continue;
        const float g0 = gradient[n + offset[c]][axis];
        const float g1 = gradient[n + offset[c | bit]][axis];
        const double f0 = value_[n + offset[c]], f1 = value_[n + offset[c | bit]];
        worst = std::max(worst, static_cast<double>(std::abs(g1 - g0)));
        trapezoid = std::max(trapezoid, std::abs(f1 - f0 - 0.5 * (g0 + g1) * h_));
      }
      estimate += worst;
    }
    estimate *= h_ / 4;
    return !(estimate > kInterpolationTolerance || trapezoid > kInterpolationTolerance);
  };
  exact_.assign(static_cast<size_t>(nx_ - 1) * (ny_ - 1) * (nz_ - 1), 0);
  for (int k = 0; k + 1 < nz_; ++k) {
    for (int j = 0; j + 1 < ny_; ++j) {
      for (int i = 0; i + 1 < nx_; ++i) {
        const int n = Node(i, j, k);
        bool all_far_out = true, all_far_in = true, any_bounded = false;
        for (int c = 0; c < 8; ++c) {
          const double v = value_[n + offset[c]];
          all_far_out = all_far_out && v >= far;
          all_far_in = all_far_in && v <= -far;
          any_bounded = any_bounded || bounded[n + offset[c]];
        }
        if (all_far_out || all_far_in) continue;
        // A bounded corner has no exact value or gradient to judge by.
        if (any_bounded || !corners_agree(n)) {
          exact_[i + (nx_ - 1) * (j + (ny_ - 1) * k)] = 1;
          ++exact_count_;
        }
      }
    }
  }
}

}  // namespace stowsim::validator::internal
