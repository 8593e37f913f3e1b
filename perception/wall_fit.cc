#include "perception/wall_fit.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <chrono>
#include <iostream>
static double Now(){return std::chrono::duration<double,std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();}

namespace stowsim::perception {
namespace {

/// One accepted wall point: the three grid nodes of the triangle it falls in,
/// their hat-function values there, and its signed distance to the nominal plane.
struct WallSample {
  std::array<int, 3> node;
  std::array<double, 3> weight;
  double d;
};

/// The nominal face as a parametrised rectangle: node (i, j) sits at
/// origin + u_axis * i / (n - 1) + v_axis * j / (n - 1).
struct FaceFrame {
  Eigen::Vector3d origin, u_axis, v_axis, normal;
  int n = 0;
};

FaceFrame MakeFrame(const TriangleMesh& nominal, WallFace face, int n) {
  FaceFrame frame;
  frame.n = n;
  frame.origin = nominal.vertices[0];
  frame.u_axis = nominal.vertices[n - 1] - frame.origin;
  frame.v_axis = nominal.vertices[static_cast<size_t>(n - 1) * n] - frame.origin;
  frame.normal = PodGeometry::OutwardNormal(face);
  return frame;
}

/// Barycentric coordinates of q in the grid-unit triangle (a, b, c).
Eigen::Vector3d Barycentric(const Eigen::Vector2d& q, const Eigen::Vector2d& a,
                            const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const Eigen::Vector2d e0 = b - a, e1 = c - a, e2 = q - a;
  const double den = e0.x() * e1.y() - e1.x() * e0.y();
  assert(std::abs(den) > 1e-12);
  const double s = (e2.x() * e1.y() - e1.x() * e2.y()) / den;
  const double t = (e0.x() * e2.y() - e2.x() * e0.y()) / den;
  return Eigen::Vector3d(1 - s - t, s, t);
}

Eigen::Vector2d GridPosition(int node, int n) { return Eigen::Vector2d(node % n, node / n); }

/// Locates grid position (x, y) in the nominal triangulation: of the two
/// triangles of cell (i, j), triangles 2 (j (n - 1) + i) and the next
/// (NominalWall order), the one that contains it.
WallSample Locate(const TriangleMesh& nominal, int n, double x, double y, double d) {
  const int i = std::clamp(static_cast<int>(std::floor(x)), 0, n - 2);
  const int j = std::clamp(static_cast<int>(std::floor(y)), 0, n - 2);
  const Eigen::Vector2d q(x, y);
  const size_t first = 2 * (static_cast<size_t>(j) * (n - 1) + i);
  std::array<Eigen::Vector3d, 2> w;
  for (int t = 0; t < 2; ++t) {
    const Eigen::Vector3i& tri = nominal.triangles[first + t];
    w[t] = Barycentric(q, GridPosition(tri[0], n), GridPosition(tri[1], n),
                       GridPosition(tri[2], n));
  }
  const int best = w[0].minCoeff() >= w[1].minCoeff() ? 0 : 1;
  const Eigen::Vector3i& tri = nominal.triangles[first + best];
  const Eigen::Vector3d clamped = w[best].cwiseMax(0.0);
  WallSample sample;
  sample.d = d;
  for (int a = 0; a < 3; ++a) {
    sample.node[a] = tri[a];
    sample.weight[a] = clamped[a] / clamped.sum();
  }
  return sample;
}

bool IsBorder(int node, int n) {
  const int i = node % n, j = node / n;
  return i == 0 || j == 0 || i == n - 1 || j == n - 1;
}

WallFaceFit FitFace(const std::vector<WallSample>& samples,
                    const std::vector<Eigen::Vector2d>& grid_xy, const TriangleMesh& nominal,
                    const FaceFrame& frame, const WallFitOptions& options) {
  const int n = frame.n;
  const int nodes = n * n;
  WallFaceFit fit;
  fit.mesh = nominal;
  fit.displacement.assign(nodes, 0.0);
  fit.support.assign(nodes, 0.0);
  fit.observed.assign(nodes, 0);
  fit.fixed.assign(nodes, 1);
  fit.accepted_points = static_cast<int>(samples.size());

  double t00 = Now();
  // Support: hat-function mass per node, and whether any point lies within
  // support_radius node spacings.
  std::vector<int> nearby(nodes, 0);
  const double radius = options.support_radius, r2 = radius * radius;
  for (size_t p = 0; p < samples.size(); ++p) {
    for (int a = 0; a < 3; ++a) fit.support[samples[p].node[a]] += samples[p].weight[a];
    const Eigen::Vector2d& q = grid_xy[p];
    const int i0 = std::max(0, static_cast<int>(std::ceil(q.x() - radius)));
    const int i1 = std::min(n - 1, static_cast<int>(std::floor(q.x() + radius)));
    const int j0 = std::max(0, static_cast<int>(std::ceil(q.y() - radius)));
    const int j1 = std::min(n - 1, static_cast<int>(std::floor(q.y() + radius)));
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        const double dx = i - q.x(), dy = j - q.y();
        if (dx * dx + dy * dy <= r2) nearby[j * n + i] = 1;
      }
    }
  }

  double ta = Now();
  // Unknowns: interior nodes with support nearby; all others stay at 0.
  std::vector<int> unknown(nodes, -1);
  int m = 0;
  for (int k = 0; k < nodes; ++k) {
    if (IsBorder(k, n) || !nearby[k]) continue;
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

  double tb = Now();
  double tsolve = 0;
  // Iteratively reweighted least squares with Huber weights.
  Eigen::VectorXd x = Eigen::VectorXd::Zero(m);
  std::vector<double> rho(samples.size(), 1.0);
  for (int round = 0; round <= options.robust_iterations; ++round) {
    if (round > 0) {
      for (size_t p = 0; p < samples.size(); ++p) {
        const WallSample& s = samples[p];
        double predicted = 0;
        for (int a = 0; a < 3; ++a) {
          const int u = unknown[s.node[a]];
          if (u >= 0) predicted += s.weight[a] * x[u];
        }
        const double r = std::abs(s.d - predicted);
        rho[p] = r <= options.huber_threshold ? 1.0 : options.huber_threshold / r;
      }
    }
    Eigen::MatrixXd A = prior;
    Eigen::VectorXd b = Eigen::VectorXd::Zero(m);
    for (size_t p = 0; p < samples.size(); ++p) {
      const WallSample& s = samples[p];
      for (int a = 0; a < 3; ++a) {
        const int ua = unknown[s.node[a]];
        if (ua < 0) continue;
        const double wa = rho[p] * s.weight[a];
        b[ua] += wa * s.d;
        for (int c = 0; c < 3; ++c) {
          const int uc = unknown[s.node[c]];
          if (uc >= 0) A(ua, uc) += wa * s.weight[c];
        }
      }
    }
    double ts = Now();
    x = A.ldlt().solve(b);
    tsolve += Now() - ts;
  }

  if (getenv("TIMING")) std::cerr << "  support " << ta - t00 << " prior " << tb - ta << " irls " << Now() - tb << " of which solve " << tsolve << " m " << m << "\n";
  for (int k = 0; k < nodes; ++k) {
    if (unknown[k] < 0) continue;
    // The data never lie beyond max_deviation; a weakly constrained node may not either.
    fit.displacement[k] = std::clamp(x[unknown[k]], -options.max_deviation, options.max_deviation);
    fit.mesh.vertices[k] += frame.normal * fit.displacement[k];
  }
  return fit;
}

std::string Text(double value) {
  std::ostringstream s;
  s << value;
  return s.str();
}

}  // namespace

std::string ValidateWallFitOptions(const WallFitOptions& o) {
  if (!(o.max_deviation > 0)) return "max_deviation = " + Text(o.max_deviation) + ", must be > 0";
  if (!(o.min_normal_cos >= -1 && o.min_normal_cos <= 1)) {
    return "min_normal_cos = " + Text(o.min_normal_cos) + ", must be in [-1, 1]";
  }
  if (!(o.support_radius > 0)) {
    return "support_radius = " + Text(o.support_radius) + ", must be > 0";
  }
  if (!(o.min_support > 0)) return "min_support = " + Text(o.min_support) + ", must be > 0";
  if (!(o.smoothness >= 0)) return "smoothness = " + Text(o.smoothness) + ", must be >= 0";
  if (!(o.nominal_pull >= 0)) return "nominal_pull = " + Text(o.nominal_pull) + ", must be >= 0";
  if (!(o.huber_threshold > 0)) {
    return "huber_threshold = " + Text(o.huber_threshold) + ", must be > 0";
  }
  if (o.robust_iterations < 0) {
    return "robust_iterations = " + std::to_string(o.robust_iterations) + ", must be >= 0";
  }
  return "";
}

std::array<WallFaceFit, kNumWallFaces> FitWallsDetailed(const PointCloud& cloud,
                                                        const PodGeometry& pod, int nodes,
                                                        const WallFitOptions& options) {
  if (nodes < 2) {
    throw std::invalid_argument("FitWalls: nodes = " + std::to_string(nodes) + ", must be >= 2");
  }
  if (const std::string error = ValidateWallFitOptions(options); !error.empty()) {
    throw std::invalid_argument("FitWalls: " + error);
  }
  const size_t count = cloud.p_B.size();
  if (cloud.id.size() != count || (!cloud.n_B.empty() && cloud.n_B.size() != count)) {
    throw std::invalid_argument("FitWalls: cloud.id and cloud.n_B must have one entry per point");
  }
  const int n = nodes;
  const double cell_margin = 0.5;  // grid units of slack around the face's rectangle

  std::array<TriangleMesh, kNumWallFaces> nominal;
  std::array<FaceFrame, kNumWallFaces> frame;
  std::array<std::vector<WallSample>, kNumWallFaces> samples;
  std::array<std::vector<Eigen::Vector2d>, kNumWallFaces> grid_xy;
  std::array<int, kNumWallFaces> rejected{};
  for (int f = 0; f < kNumWallFaces; ++f) {
    const auto face = static_cast<WallFace>(f);
    nominal[f] = pod.NominalWall(face, n);
    assert(nominal[f].triangles.size() == 2 * static_cast<size_t>(n - 1) * (n - 1));
    frame[f] = MakeFrame(nominal[f], face, n);
  }

  double t0 = Now();
  for (size_t p = 0; p < count; ++p) {
    const int id = cloud.id[p];
    if (id < 1 || id > kNumWallFaces) continue;
    const int f = id - 1;
    const FaceFrame& fr = frame[f];
    const Eigen::Vector3d r = cloud.p_B[p] - fr.origin;
    const double d = r.dot(fr.normal);
    bool ok = std::abs(d) <= options.max_deviation;
    if (ok && !cloud.n_B.empty() && !cloud.n_B[p].isZero()) {
      ok = -cloud.n_B[p].dot(fr.normal) >= options.min_normal_cos;
    }
    const double x = r.dot(fr.u_axis) / fr.u_axis.squaredNorm() * (n - 1);
    const double y = r.dot(fr.v_axis) / fr.v_axis.squaredNorm() * (n - 1);
    ok = ok && x >= -cell_margin && x <= n - 1 + cell_margin && y >= -cell_margin &&
         y <= n - 1 + cell_margin;
    if (!ok) {
      ++rejected[f];
      continue;
    }
    const double xc = std::clamp(x, 0.0, n - 1.0), yc = std::clamp(y, 0.0, n - 1.0);
    samples[f].push_back(Locate(nominal[f], n, xc, yc, d));
    grid_xy[f].emplace_back(xc, yc);
  }

  double t1 = Now();
  std::array<WallFaceFit, kNumWallFaces> fits;
  for (int f = 0; f < kNumWallFaces; ++f) {
    fits[f] = FitFace(samples[f], grid_xy[f], nominal[f], frame[f], options);
    fits[f].rejected_points = rejected[f];
  }
  double t2 = Now();
  if (getenv("TIMING")) std::cerr << "assoc " << t1 - t0 << " fit " << t2 - t1 << "\n";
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
