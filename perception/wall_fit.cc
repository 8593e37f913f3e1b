#include "perception/wall_fit.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

namespace stowsim::perception {
namespace {

/// One accepted wall point: the nominal triangle it falls in, its barycentric
/// coordinates there (the hat-function values of the triangle's nodes; the
/// first is 1 - w1 - w2) and its signed distance to the nominal plane. Kept
/// small: a view has ~10^5 of them.
struct WallSample {
  int triangle;
  float w1, w2;
  float d;
};

/// The nominal face as a parametrised rectangle: node (i, j) sits at
/// origin + u_axis * i / (n - 1) + v_axis * j / (n - 1).
struct FaceFrame {
  Eigen::Vector3d origin, u_axis, v_axis, normal;
  double u_scale = 0, v_scale = 0;  ///< (n - 1) / |axis|^2: grid units per unit of r . axis
  int n = 0;
};

FaceFrame MakeFrame(const TriangleMesh& nominal, WallFace face, int n) {
  FaceFrame frame;
  frame.n = n;
  frame.origin = nominal.vertices[0];
  frame.u_axis = nominal.vertices[n - 1] - frame.origin;
  frame.v_axis = nominal.vertices[static_cast<size_t>(n - 1) * n] - frame.origin;
  frame.normal = PodGeometry::OutwardNormal(face);
  frame.u_scale = (n - 1) / frame.u_axis.squaredNorm();
  frame.v_scale = (n - 1) / frame.v_axis.squaredNorm();
  return frame;
}

Eigen::Vector2d GridPosition(int node, int n) { return Eigen::Vector2d(node % n, node / n); }

/// The nominal triangulation in grid units (node (i, j) at (i, j)), arranged
/// for point location: cell (i, j) holds triangles 2 (j (n - 1) + i) and the
/// next (NominalWall order), each with the affine map from a grid position to
/// its barycentric coordinates.
class GridLocator {
 public:
  GridLocator(const TriangleMesh& nominal, int n) : n_(n) {
    assert(nominal.triangles.size() == 2 * static_cast<size_t>(n - 1) * (n - 1));
    for (const Eigen::Vector3i& tri : nominal.triangles) {
      const Eigen::Vector2d a = GridPosition(tri[0], n), b = GridPosition(tri[1], n),
                            c = GridPosition(tri[2], n);
      // Rows give w = row . (x, y, 1) for the three vertices.
      Eigen::Matrix3d corners;
      corners << a.x(), b.x(), c.x(), a.y(), b.y(), c.y(), 1, 1, 1;
      triangles_.push_back({tri, corners.inverse()});
    }
  }

  WallSample Locate(double x, double y, double d) const {
    const int i = std::clamp(static_cast<int>(std::floor(x)), 0, n_ - 2);
    const int j = std::clamp(static_cast<int>(std::floor(y)), 0, n_ - 2);
    const Eigen::Vector3d q(x, y, 1);
    const int first = 2 * (j * (n_ - 1) + i);
    const Eigen::Vector3d w0 = triangles_[first].to_barycentric * q;
    const Eigen::Vector3d w1 = triangles_[first + 1].to_barycentric * q;
    const bool second = w1.minCoeff() > w0.minCoeff();
    const Eigen::Vector3d w = (second ? w1 : w0).cwiseMax(0.0);
    const double sum = w.sum();
    return WallSample{first + (second ? 1 : 0), static_cast<float>(w[1] / sum),
                      static_cast<float>(w[2] / sum), static_cast<float>(d)};
  }

  const Eigen::Vector3i& nodes(int triangle) const { return triangles_[triangle].nodes; }

 private:
  struct Triangle {
    Eigen::Vector3i nodes;
    Eigen::Matrix3d to_barycentric;
  };
  int n_;
  std::vector<Triangle> triangles_;
};

bool IsBorder(int node, int n) {
  const int i = node % n, j = node / n;
  return i == 0 || j == 0 || i == n - 1 || j == n - 1;
}

/// The accepted points of one face and what they say about each node.
struct FaceData {
  std::vector<WallSample> samples;
  std::vector<double> support;  ///< hat-function mass per node
  std::vector<uint8_t> nearby;  ///< 1 where a point lies within support_radius
  int rejected = 0;
};

/// Marks the nodes within `radius` grid units of grid position (x, y).
void MarkNearby(double x, double y, double radius, int n, std::vector<uint8_t>* nearby) {
  const int i0 = std::max(0, static_cast<int>(std::ceil(x - radius)));
  const int i1 = std::min(n - 1, static_cast<int>(std::floor(x + radius)));
  const int j0 = std::max(0, static_cast<int>(std::ceil(y - radius)));
  const int j1 = std::min(n - 1, static_cast<int>(std::floor(y + radius)));
  const double r2 = radius * radius;
  for (int j = j0; j <= j1; ++j) {
    uint8_t* row = nearby->data() + static_cast<size_t>(j) * n;
    const double dy2 = (j - y) * (j - y);
    for (int i = i0; i <= i1; ++i) {
      if (!row[i] && (i - x) * (i - x) + dy2 <= r2) row[i] = 1;
    }
  }
}

WallFaceFit FitFace(const FaceData& data, const GridLocator& locator, const TriangleMesh& nominal,
                    const FaceFrame& frame, const WallFitOptions& options) {
  const int n = frame.n;
  const int nodes = n * n;
  WallFaceFit fit;
  fit.mesh = nominal;
  fit.displacement.assign(nodes, 0.0);
  fit.support = data.support;
  fit.observed.assign(nodes, 0);
  fit.fixed.assign(nodes, 1);
  fit.accepted_points = static_cast<int>(data.samples.size());
  fit.rejected_points = data.rejected;

  // Unknowns: interior nodes with points nearby; all others stay at 0.
  std::vector<int> unknown(nodes, -1);
  int m = 0;
  for (int k = 0; k < nodes; ++k) {
    if (IsBorder(k, n) || !data.nearby[k]) continue;
    unknown[k] = m++;
    fit.fixed[k] = 0;
    fit.observed[k] = fit.support[k] >= options.min_support;
  }
  if (m == 0) return fit;

  // The fixed part of the normal equations: membrane and nominal pull.
  Eigen::MatrixXd prior = Eigen::MatrixXd::Zero(m, m);
  const auto add_edge = [&](int k, int l) {
    const int a = unknown[k], b = unknown[l];
    if (a >= 0) prior(a, a) += options.smoothness;
    if (b >= 0) prior(b, b) += options.smoothness;
    if (a >= 0 && b >= 0) {
      prior(a, b) -= options.smoothness;
      prior(b, a) -= options.smoothness;
    }
  };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      if (i + 1 < n) add_edge(j * n + i, j * n + i + 1);
      if (j + 1 < n) add_edge(j * n + i, (j + 1) * n + i);
    }
  }
  for (int k = 0; k < nodes; ++k) {
    if (unknown[k] < 0) continue;
    const double deficit = std::max(0.0, 1.0 - fit.support[k] / options.min_support);
    // A tiny ridge keeps the system definite even with smoothness = nominal_pull = 0.
    prior(unknown[k], unknown[k]) += options.nominal_pull * deficit + 1e-9;
  }

  // Per triangle, the unknown index of each of its nodes (-1: held at 0).
  const int triangles = static_cast<int>(nominal.triangles.size());
  std::vector<Eigen::Vector3i> tri_unknown(triangles);
  for (int t = 0; t < triangles; ++t) {
    const Eigen::Vector3i& tri = locator.nodes(t);
    tri_unknown[t] = Eigen::Vector3i(unknown[tri[0]], unknown[tri[1]], unknown[tri[2]]);
  }

  // Iteratively reweighted least squares with Huber weights. Each round sums
  // the points' contributions per triangle (3 x 3 blocks, cache resident) and
  // then scatters the blocks into the system.
  Eigen::VectorXd x = Eigen::VectorXd::Zero(m);
  std::vector<Eigen::Matrix3d> block(triangles);
  std::vector<Eigen::Vector3d> rhs(triangles), node_value(triangles, Eigen::Vector3d::Zero());
  for (int round = 0; round <= options.robust_iterations; ++round) {
    std::fill(block.begin(), block.end(), Eigen::Matrix3d::Zero());
    std::fill(rhs.begin(), rhs.end(), Eigen::Vector3d::Zero());
    for (const WallSample& s : data.samples) {
      const Eigen::Vector3d w(1.0 - s.w1 - s.w2, s.w1, s.w2);
      double rho = 1.0;
      if (round > 0) {
        const double r = std::abs(s.d - w.dot(node_value[s.triangle]));
        if (r > options.huber_threshold) rho = options.huber_threshold / r;
      }
      const Eigen::Vector3d rw = rho * w;
      block[s.triangle].noalias() += rw * w.transpose();
      rhs[s.triangle] += rw * s.d;
    }
    Eigen::MatrixXd A = prior;
    Eigen::VectorXd b = Eigen::VectorXd::Zero(m);
    for (int t = 0; t < triangles; ++t) {
      const Eigen::Vector3i& u = tri_unknown[t];
      for (int a = 0; a < 3; ++a) {
        if (u[a] < 0) continue;
        b[u[a]] += rhs[t][a];
        for (int c = 0; c < 3; ++c) {
          if (u[c] >= 0) A(u[a], u[c]) += block[t](a, c);
        }
      }
    }
    x = A.llt().solve(b);  // symmetric positive definite: the prior's diagonal is > 0
    for (int t = 0; t < triangles; ++t) {
      for (int a = 0; a < 3; ++a) {
        node_value[t][a] = tri_unknown[t][a] >= 0 ? x[tri_unknown[t][a]] : 0.0;
      }
    }
  }

  for (int k = 0; k < nodes; ++k) {
    if (unknown[k] < 0) continue;
    // The data never lie beyond max_deviation; a weakly constrained node may not either.
    fit.displacement[k] = std::clamp(x[unknown[k]], -options.max_deviation, options.max_deviation);
    fit.mesh.vertices[k] += frame.normal * fit.displacement[k];
  }
  return fit;
}

}  // namespace

OptionChecks CheckWallFitOptions(const WallFitOptions& o) {
  OptionChecks checks;
  checks.Above("max_deviation", o.max_deviation, 0);
  checks.InRange("min_normal_cos", o.min_normal_cos, -1, 1);
  checks.Above("support_radius", o.support_radius, 0);
  checks.Above("min_support", o.min_support, 0);
  checks.AtLeast("smoothness", o.smoothness, 0);
  checks.AtLeast("nominal_pull", o.nominal_pull, 0);
  checks.Above("huber_threshold", o.huber_threshold, 0);
  checks.Require(o.robust_iterations >= 0, "robust_iterations", o.robust_iterations,
                 "must be >= 0");
  return checks;
}

std::array<WallFaceFit, kNumWallFaces> FitWallsDetailed(const PointCloud& cloud,
                                                        const PodGeometry& pod, int nodes,
                                                        const WallFitOptions& options) {
  if (nodes < 2) {
    throw std::invalid_argument("FitWalls: nodes = " + std::to_string(nodes) + ", must be >= 2");
  }
  CheckWallFitOptions(options).ThrowInvalidArgumentIfAny("FitWalls");
  const size_t count = cloud.p_B.size();
  if (cloud.id.size() != count || (!cloud.n_B.empty() && cloud.n_B.size() != count)) {
    throw std::invalid_argument("FitWalls: cloud.id and cloud.n_B must have one entry per point");
  }
  const int n = nodes;
  const double cell_margin = 0.5;  // grid units of slack around the face's rectangle

  std::array<TriangleMesh, kNumWallFaces> nominal;
  std::vector<GridLocator> locator;
  std::array<FaceFrame, kNumWallFaces> frame;
  std::array<FaceData, kNumWallFaces> data;
  std::array<size_t, kNumWallFaces> labelled{};
  for (const uint8_t id : cloud.id) {
    if (id >= 1 && id <= kNumWallFaces) ++labelled[id - 1];
  }
  for (int f = 0; f < kNumWallFaces; ++f) {
    const auto face = static_cast<WallFace>(f);
    nominal[f] = pod.NominalWall(face, n);
    locator.emplace_back(nominal[f], n);
    frame[f] = MakeFrame(nominal[f], face, n);
    data[f].samples.reserve(labelled[f]);
    data[f].support.assign(static_cast<size_t>(n) * n, 0.0);
    data[f].nearby.assign(static_cast<size_t>(n) * n, 0);
  }

  // Association: mask id, then signed distance, normal agreement and extent.
  for (size_t p = 0; p < count; ++p) {
    const int id = cloud.id[p];
    if (id < 1 || id > kNumWallFaces) continue;
    const int f = id - 1;
    const FaceFrame& fr = frame[f];
    FaceData& face_data = data[f];
    const Eigen::Vector3d r = cloud.p_B[p] - fr.origin;
    const double d = r.dot(fr.normal);
    bool ok = std::abs(d) <= options.max_deviation;
    if (ok && !cloud.n_B.empty() && !cloud.n_B[p].isZero()) {
      ok = -cloud.n_B[p].dot(fr.normal) >= options.min_normal_cos;
    }
    const double x = r.dot(fr.u_axis) * fr.u_scale, y = r.dot(fr.v_axis) * fr.v_scale;
    ok = ok && x >= -cell_margin && x <= n - 1 + cell_margin && y >= -cell_margin &&
         y <= n - 1 + cell_margin;
    if (!ok) {
      ++face_data.rejected;
      continue;
    }
    const double xc = std::clamp(x, 0.0, n - 1.0), yc = std::clamp(y, 0.0, n - 1.0);
    const WallSample s = locator[f].Locate(xc, yc, d);
    face_data.samples.push_back(s);
    const Eigen::Vector3i& tri = locator[f].nodes(s.triangle);
    face_data.support[tri[0]] += 1.0 - s.w1 - s.w2;
    face_data.support[tri[1]] += s.w1;
    face_data.support[tri[2]] += s.w2;
    MarkNearby(xc, yc, options.support_radius, n, &face_data.nearby);
  }

  std::array<WallFaceFit, kNumWallFaces> fits;
  for (int f = 0; f < kNumWallFaces; ++f) {
    fits[f] = FitFace(data[f], locator[f], nominal[f], frame[f], options);
  }
  return fits;
}

std::array<TriangleMesh, kNumWallFaces> FitWalls(const PointCloud& cloud, const PodGeometry& pod,
                                                 int nodes, const WallFitOptions& options) {
  std::array<WallFaceFit, kNumWallFaces> fits = FitWallsDetailed(cloud, pod, nodes, options);
  std::array<TriangleMesh, kNumWallFaces> walls;
  for (int f = 0; f < kNumWallFaces; ++f) walls[f] = std::move(fits[f].mesh);
  return walls;
}

}  // namespace stowsim::perception
