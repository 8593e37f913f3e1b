#include "perception/internal/p2_wall_field.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stowsim::perception::internal {

WallField::WallField(const TriangleMesh& wall, int lattice) {
  if (wall.triangles.empty()) return;
  Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3i& t : wall.triangles) {
    normal_sum += (wall.vertices[t[1]] - wall.vertices[t[0]])
                      .cross(wall.vertices[t[2]] - wall.vertices[t[0]]);
  }
  normal_sum.cwiseAbs().maxCoeff(&axis_);
  // Triangles face into the bin, so outward is against the mean normal.
  outward_ = normal_sum[axis_] > 0 ? -1 : 1;
  const int ua = u_axis(), va = v_axis();
  const Eigen::AlignedBox3d box = wall.Bounds();
  nu_ = nv_ = std::max(2, lattice);
  u0_ = box.min()[ua];
  v0_ = box.min()[va];
  du_ = std::max(box.sizes()[ua], 1e-9) / (nu_ - 1);
  dv_ = std::max(box.sizes()[va], 1e-9) / (nv_ - 1);

  // Rasterize each triangle's projection; where triangles overlap keep the innermost.
  const double unset = std::numeric_limits<double>::quiet_NaN();
  heights_.assign(static_cast<size_t>(nu_) * nv_, unset);
  for (const Eigen::Vector3i& t : wall.triangles) {
    const Eigen::Vector3d& a = wall.vertices[t[0]];
    const Eigen::Vector3d& b = wall.vertices[t[1]];
    const Eigen::Vector3d& c = wall.vertices[t[2]];
    const Eigen::Vector2d pa(a[ua], a[va]), pb(b[ua], b[va]), pc(c[ua], c[va]);
    const double area = (pb - pa).x() * (pc - pa).y() - (pb - pa).y() * (pc - pa).x();
    if (std::abs(area) < 1e-18) continue;
    const double umin = std::min({pa.x(), pb.x(), pc.x()}),
                 umax = std::max({pa.x(), pb.x(), pc.x()});
    const double vmin = std::min({pa.y(), pb.y(), pc.y()}),
                 vmax = std::max({pa.y(), pb.y(), pc.y()});
    const int iu0 = std::max(0, static_cast<int>(std::floor((umin - u0_) / du_)));
    const int iu1 = std::min(nu_ - 1, static_cast<int>(std::ceil((umax - u0_) / du_)));
    const int iv0 = std::max(0, static_cast<int>(std::floor((vmin - v0_) / dv_)));
    const int iv1 = std::min(nv_ - 1, static_cast<int>(std::ceil((vmax - v0_) / dv_)));
    const double eps = 1e-9;
    for (int iu = iu0; iu <= iu1; ++iu) {
      for (int iv = iv0; iv <= iv1; ++iv) {
        const Eigen::Vector2d p(u0_ + iu * du_, v0_ + iv * dv_);
        const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& q,
                              const Eigen::Vector2d& r) {
          return (q - o).x() * (r - o).y() - (q - o).y() * (r - o).x();
        };
        const double wa = cross(pb, pc, p) / area, wb = cross(pc, pa, p) / area;
        const double wc = 1.0 - wa - wb;
        if (wa < -eps || wb < -eps || wc < -eps) continue;
        const double h = wa * a[axis_] + wb * b[axis_] + wc * c[axis_];
        double& cell = heights_[iu * nv_ + iv];
        if (std::isnan(cell) || outward_ * (h - cell) < 0) cell = h;
      }
    }
  }
  // Fill lattice points no triangle covered (a ragged rim) from covered neighbours.
  for (int pass = 0; pass < std::max(nu_, nv_); ++pass) {
    bool missing = false;
    std::vector<double> next = heights_;
    for (int iu = 0; iu < nu_; ++iu) {
      for (int iv = 0; iv < nv_; ++iv) {
        if (!std::isnan(heights_[iu * nv_ + iv])) continue;
        double sum = 0;
        int count = 0;
        for (int du = -1; du <= 1; ++du) {
          for (int dv = -1; dv <= 1; ++dv) {
            const int ju = iu + du, jv = iv + dv;
            if (ju < 0 || jv < 0 || ju >= nu_ || jv >= nv_) continue;
            const double h = heights_[ju * nv_ + jv];
            if (!std::isnan(h)) {
              sum += h;
              ++count;
            }
          }
        }
        if (count > 0) {
          next[iu * nv_ + iv] = sum / count;
        } else {
          missing = true;
        }
      }
    }
    heights_.swap(next);
    if (!missing) break;
  }
  for (double& h : heights_) {
    if (std::isnan(h)) h = box.center()[axis_];
  }
  inner_ = outer_ = heights_[0];
  for (const double h : heights_) {
    if (outward_ * (h - inner_) < 0) inner_ = h;
    if (outward_ * (h - outer_) > 0) outer_ = h;
  }
}

double WallField::Height(double u, double v) const {
  const double fu = std::clamp((u - u0_) / du_, 0.0, nu_ - 1.0);
  const double fv = std::clamp((v - v0_) / dv_, 0.0, nv_ - 1.0);
  const int iu = std::min(static_cast<int>(fu), nu_ - 2);
  const int iv = std::min(static_cast<int>(fv), nv_ - 2);
  const double tu = fu - iu, tv = fv - iv;
  const double* h = &heights_[iu * nv_ + iv];
  return (1 - tu) * ((1 - tv) * h[0] + tv * h[1]) + tu * ((1 - tv) * h[nv_] + tv * h[nv_ + 1]);
}

WallFields MakeWallFields(const std::array<TriangleMesh, kNumWallFaces>& walls) {
  WallFields fields;
  for (int f = 0; f < kNumWallFaces; ++f) fields[f] = WallField(walls[f]);
  return fields;
}

}  // namespace stowsim::perception::internal
