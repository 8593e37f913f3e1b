// DBSCAN on hand-built point sets with known clusters, border and noise points.
#include "validator/dbscan.h"

#include <gtest/gtest.h>

namespace stowsim::validator {
namespace {

using V = Eigen::Vector3d;

TEST(DbscanTest, TwoClustersABorderPointAndNoise) {
  std::vector<V> p;
  // Cluster A: 5 points within 1 cm of the origin (all core with min 5, eps 3 cm).
  for (int i = 0; i < 5; ++i) p.push_back(V(0.002 * i, 0, 0));
  // Border point of A: 2.9 cm from the last A point, only 2 neighbours of its own.
  p.push_back(V(0.008 + 0.029, 0, 0));
  // Cluster B, far away.
  for (int i = 0; i < 5; ++i) p.push_back(V(1.0, 0.001 * i, 0));
  // Noise: isolated.
  p.push_back(V(0.5, 0.5, 0.5));
  // Two points near each other but too few for a cluster.
  p.push_back(V(-0.5, 0, 0));
  p.push_back(V(-0.51, 0, 0));
  const std::vector<int> labels = Dbscan(p, 0.03, 5);
  ASSERT_EQ(labels.size(), p.size());
  for (int i = 0; i < 5; ++i) EXPECT_EQ(labels[i], 0);
  EXPECT_EQ(labels[5], 0) << "border point joins the cluster that reaches it";
  for (int i = 6; i < 11; ++i) EXPECT_EQ(labels[i], 1);
  EXPECT_EQ(labels[11], -1);
  EXPECT_EQ(labels[12], -1);
  EXPECT_EQ(labels[13], -1);
  EXPECT_EQ(CountClusters(labels), 2);
}

TEST(DbscanTest, ChainOfCorePointsIsOneCluster) {
  // Points 1 cm apart on a line: each has >= 5 neighbours within 3 cm except
  // near the ends, and density-connectivity links the whole chain.
  std::vector<V> p;
  for (int i = 0; i < 30; ++i) p.push_back(V(0.01 * i, 0, 0));
  const std::vector<int> labels = Dbscan(p, 0.03, 5);
  for (int l : labels) EXPECT_EQ(l, 0);
}

TEST(DbscanTest, EpsIsInclusiveAndMinPointsCountsTheCentre) {
  // The origin has exactly 5 points within eps (itself and 3 at exactly eps): a
  // core point whose cluster takes the rest as border points; with min 6, all noise.
  std::vector<V> p = {V(0, 0, 0), V(0.03, 0, 0), V(0, 0.03, 0), V(0, 0, 0.03), V(0.01, 0.01, 0.01)};
  EXPECT_EQ(CountClusters(Dbscan(p, 0.03, 5)), 1);
  for (int l : Dbscan(p, 0.03, 6)) EXPECT_EQ(l, -1);
}

TEST(DbscanTest, NoiseVisitedFirstBecomesBorderOfTheFirstClusterReachingIt) {
  // Hand-computed (eps 3 cm, min 5). Index 0 at x = 3.5 cm has 4 points within
  // eps (itself, x = 0.6 and 0.8 cm of cluster A at 2.9 and 2.7 cm, x = 6.35 cm of
  // cluster B at 2.85 cm): not core, so it is labelled noise when visited first.
  // Cluster B (indices 1-5, x = 6.35 .. 7.15 cm) is discovered next, becomes
  // cluster 0 and reaches index 0 as a border point; cluster A (indices 6-10,
  // x = 0 .. 0.8 cm) is cluster 1 and cannot take index 0 any more. Index 11 is
  // noise; index 0 is not counted as its own cluster.
  std::vector<V> p = {V(0.035, 0, 0)};
  for (int i = 0; i < 5; ++i) p.push_back(V(0.0635 + 0.002 * i, 0, 0));
  for (int i = 0; i < 5; ++i) p.push_back(V(0.002 * i, 0, 0));
  p.push_back(V(0.035, 0.2, 0));
  const std::vector<int> labels = Dbscan(p, 0.03, 5);
  const std::vector<int> expected = {0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, -1};
  EXPECT_EQ(labels, expected);
  EXPECT_EQ(CountClusters(labels), 2);
}

TEST(DbscanTest, EmptyInput) { EXPECT_TRUE(Dbscan({}, 0.03, 5).empty()); }

TEST(DbscanTest, LatticeLabelsDoNotDependOnRoundingAtExactlyEps) {
  // Tips on a 1 cm lattice (as affordance tips are) have neighbours at exactly
  // eps = 3 cm. A 1e-9 m jitter of the points or of eps must not change a label.
  std::vector<V> lattice;
  // Chains along each axis whose neighbours are 3 lattice steps (exactly eps)
  // apart, the way tips at 1 cm steps of y, z and the extension fall: with
  // min_points 3 a point is core only if both chain neighbours count.
  for (int k = 0; k < 8; ++k) {
    lattice.push_back(V(0.01 * (3 * k) - 0.02, 0.04, 0.11));
    lattice.push_back(V(0.27, 0.01 * (3 * k) - 0.13, 0.05));
    lattice.push_back(V(0.09, -0.03, 0.01 * (3 * k) + 0.02));
  }
  const std::vector<int> reference = Dbscan(lattice, 0.03, 3);
  EXPECT_EQ(CountClusters(reference), 3) << "each chain is one cluster";
  EXPECT_EQ(Dbscan(lattice, 0.03 + 1e-9, 3), reference);
  EXPECT_EQ(Dbscan(lattice, 0.03 - 1e-9, 3), reference);
  uint64_t state = 12345;  // a fixed LCG: the jitter is seeded, not global
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<V> jittered = lattice;
    for (V& p : jittered) {
      for (int a = 0; a < 3; ++a) {
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        p[a] += 1e-9 * (static_cast<double>(state >> 11) / 9007199254740992.0 * 2 - 1);
      }
    }
    EXPECT_EQ(Dbscan(jittered, 0.03, 3), reference) << "trial " << trial;
  }
  // The slack is no wider than that: a point 3.001 cm away is not a neighbour.
  const std::vector<V> pair = {V(0, 0, 0), V(0.03001, 0, 0)};
  EXPECT_EQ(Dbscan(pair, 0.03, 2), (std::vector<int>{-1, -1}));
  const std::vector<V> exact = {V(0, 0, 0), V(0.03, 0, 0)};
  EXPECT_EQ(Dbscan(exact, 0.03, 2), (std::vector<int>{0, 0}));
}

}  // namespace
}  // namespace stowsim::validator
