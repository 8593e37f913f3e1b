// The VulcanVoxel network: shapes, and the two execution paths agreeing.
#include "model/vulcan_voxel.h"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "model/internal/conv_paths.h"

namespace stowsim::model {
namespace {

TEST(VulcanVoxelTest, OutputShapeIsThreeLogitChannels) {
  VulcanVoxel net(1);
  torch::NoGradGuard no_grad;
  const torch::Tensor y = net->forward(torch::rand({2, 6, 32, 32, 32}));
  EXPECT_EQ(y.sizes(), (std::vector<int64_t>{2, 3, 32, 32, 32}));
}

TEST(VulcanVoxelTest, FastPathMatchesReferencePath) {
  VulcanVoxel net(2);
  torch::NoGradGuard no_grad;
  const torch::Tensor x = (torch::rand({1, 6, 32, 32, 32}) > 0.7).to(torch::kFloat32);
  const torch::Tensor fast = net->forward(x, ConvPath::kOneDnn);
  const torch::Tensor ref = net->forward(x, ConvPath::kReference);
  const double scale = ref.abs().max().item<double>();
  EXPECT_GT(scale, 0);
  EXPECT_LT((fast - ref).abs().max().item<double>(), 1e-4 * scale);
}

// The backward of each layer on the fast path against the reference path,
// with the bound that float32 rounding allows.
//
// Why per layer and not the whole network's parameter gradients, as this test
// did before: the network's gradient is discontinuous in its activations (each
// ReLU's mask), and the two paths round the forward differently (~1e-7
// relative), so a pre-activation near 0 can fall on the other side on one path
// and switch a whole term of a gradient on or off. The whole-network comparison
// measured a max relative error of ~3e-7 in 15 of 20 processes and 2.4e-5 to
// 3.5e-4 (up0_w, dec0_w) in the other 5 (a failing run reported 1.1e-3 on
// up2_w); each path repeated bit for bit within a process, one thread. We did
// not pin down what differs between processes; with a discontinuity in the
// function compared, no tolerance is safe. One layer alone, with the same
// input, weights and upstream gradient on both paths, is bilinear: every
// gradient element is a sum of K products, the same products on both paths,
// summed in another order.
//
// Bound (Higham, Accuracy and Stability of Numerical Algorithms, eq. 3.5, for
// any summation order, with or without FMA): a float32 sum of K products
// a_i b_i is within gamma_K * sum |a_i b_i| of the exact one, gamma_K =
// K u / (1 - K u), u = 2^-24; the two paths then differ by at most
// 2 gamma_K * sum |a_i b_i|. sum |a_i b_i| for every element at once is the
// same backward run on |x|, |w|, |upstream| (in float64, whose own rounding
// is ~1e-16 relative, negligible here). K per gradient, as upper bounds:
//   k^3 convolution, C_out channels, P output voxels, batch N:
//     d/dw, d/db: N * P;  d/dx: C_out * k^3
//   2x2x2 stride-2 transposed convolution, Q input voxels:
//     d/dw: N * Q;  d/db: N * 8 * Q;  d/dx: C_out * 8
// Elements whose products underflow (flushed to zero by oneDNN) add at most
// FLT_MIN each: + K * FLT_MIN.
struct Layer {
  const char* name;
  bool up;                          // Up2, else Conv3
  int64_t ci, co, k, stride, size;  // size: input voxels per side
};

TEST(VulcanVoxelTest, FastPathLayerGradientsMatchReferenceWithinRounding) {
  // Every layer of the network (vulcan_voxel.h), batch 2.
  const Layer layers[] = {{"enc0", false, 6, 32, 3, 2, 32},  {"enc1", false, 32, 64, 3, 2, 16},
                          {"enc2", false, 64, 128, 3, 2, 8}, {"enc3", false, 128, 256, 3, 2, 4},
                          {"up0", true, 256, 128, 2, 2, 2},  {"dec0", false, 128, 128, 3, 1, 4},
                          {"up1", true, 128, 64, 2, 2, 4},   {"dec1", false, 64, 64, 3, 1, 8},
                          {"up2", true, 64, 32, 2, 2, 8},    {"dec2", false, 32, 32, 3, 1, 16},
                          {"up3", true, 32, 16, 2, 2, 16},   {"head1", false, 22, 16, 1, 1, 32},
                          {"head2", false, 16, 3, 1, 1, 32}};
  constexpr int64_t kN = 2;
  constexpr double kU = 0x1p-24;
  const auto gamma = [](double k) { return k * kU / (1 - k * kU); };
  torch::manual_seed(3);
  double worst = 0;           // max over elements of |fast - ref| / bound
  double worst_relative = 0;  // max |fast - ref| / max |ref|, over layers and gradients
  std::string worst_at;
  for (const Layer& l : layers) {
    const int64_t out = l.up ? 2 * l.size : l.size / l.stride;
    const torch::Tensor x = torch::rand({kN, l.ci, l.size, l.size, l.size}) * 2 - 1;
    const torch::Tensor w =
        (l.up ? torch::rand({l.ci, l.co, 2, 2, 2}) : torch::rand({l.co, l.ci, l.k, l.k, l.k})) * 2 -
        1;
    const torch::Tensor b = torch::rand({l.co}) * 2 - 1;
    const torch::Tensor g = torch::rand({kN, l.co, out, out, out}) * 2 - 1;
    const auto run = [&](const torch::Tensor& xv, const torch::Tensor& wv, const torch::Tensor& bv,
                         const torch::Tensor& gv, ConvPath path) {
      const torch::Tensor xr = xv.clone().requires_grad_(true),
                          wr = wv.clone().requires_grad_(true),
                          br = bv.clone().requires_grad_(true);
      const torch::Tensor y = l.up ? internal::Up2(xr, wr, br, path)
                                   : internal::Conv3(xr, wr, br, static_cast<int>(l.stride), path);
      return torch::autograd::grad({y}, {xr, wr, br}, {gv});
    };
    const auto fast = run(x, w, b, g, ConvPath::kOneDnn);
    const auto ref = run(x, w, b, g, ConvPath::kReference);
    const auto magnitude =
        run(x.abs().to(torch::kFloat64), w.abs().to(torch::kFloat64), b.to(torch::kFloat64),
            g.abs().to(torch::kFloat64), ConvPath::kReference);
    const double p_out = static_cast<double>(out * out * out);
    const double q_in = static_cast<double>(l.size * l.size * l.size);
    const double k3 = static_cast<double>(l.k * l.k * l.k);
    const double terms[3] = {l.up ? l.co * 8.0 : l.co * k3,         // d/dx
                             l.up ? kN * q_in : kN * p_out,         // d/dw
                             l.up ? kN * 8.0 * q_in : kN * p_out};  // d/db
    const char* wrt[3] = {"x", "w", "b"};
    for (int i = 0; i < 3; ++i) {
      const torch::Tensor bound =
          2 * gamma(terms[i]) * magnitude[i] + terms[i] * std::numeric_limits<float>::min();
      const torch::Tensor diff = (fast[i].to(torch::kFloat64) - ref[i].to(torch::kFloat64)).abs();
      const double ratio = (diff / bound).max().item<double>();
      worst_relative = std::max(
          worst_relative, diff.max().item<double>() / (ref[i].abs().max().item<double>() + 1e-30));
      EXPECT_LE(ratio, 1.0) << l.name << " d/d" << wrt[i] << ": |fast - ref| exceeds the float32 "
                            << "rounding bound";
      if (ratio > worst) {
        worst = ratio;
        worst_at = std::string(l.name) + " d/d" + wrt[i];
      }
    }
  }
  // The margin, for the log: rounding errors are typically ~sqrt(K) u, far below K u.
  std::printf("max |fast - ref| / bound = %.3g (%s); max relative error %.3g\n", worst,
              worst_at.c_str(), worst_relative);
}

TEST(VulcanVoxelTest, SameSeedSameWeights) {
  VulcanVoxel a(5), b(5), c(6);
  const auto pa = a->parameters(), pb = b->parameters(), pc = c->parameters();
  EXPECT_TRUE(torch::equal(pa[0], pb[0]));
  EXPECT_FALSE(torch::equal(pa[0], pc[0]));
}

}  // namespace
}  // namespace stowsim::model
