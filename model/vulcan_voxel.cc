#include "model/vulcan_voxel.h"

#include <vector>

#include <ATen/autocast_mode.h>

#include "core/rng.h"
#include "model/internal/conv_paths.h"
#include "model/internal/init.h"

namespace stowsim::model {

namespace internal {

bool DirectOneDnn(const torch::Tensor& x, ConvPath path) {
  return path == ConvPath::kOneDnn && !x.is_cuda() && !at::autocast::is_cpu_enabled();
}

torch::Tensor Conv3(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b,
                    int stride, ConvPath path) {
  const int64_t k = w.size(2);
  const int64_t pad = k / 2;
  if (DirectOneDnn(x, path)) {
    return at::mkldnn_convolution(x.contiguous(), w, b, {pad, pad, pad}, {stride, stride, stride},
                                  {1, 1, 1}, 1);
  }
  return at::conv3d(x, w, b, {stride, stride, stride}, {pad, pad, pad});
}

torch::Tensor Up2(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b,
                  ConvPath path) {
  if (path == ConvPath::kReference || x.is_cuda()) return at::conv_transpose3d(x, w, b, {2, 2, 2});
  const int64_t n = x.size(0), ci = x.size(1), d = x.size(2), h = x.size(3), wd = x.size(4);
  const int64_t co = w.size(1);
  torch::Tensor y =
      at::matmul(x.reshape({n, ci, d * h * wd}).transpose(1, 2), w.reshape({ci, co * 8}));
  y = y.view({n, d, h, wd, co, 2, 2, 2}).permute({0, 4, 1, 5, 2, 6, 3, 7});
  // The bias in y's precision: a bfloat16 product stays bfloat16 (model/precision.h).
  return y.reshape({n, co, 2 * d, 2 * h, 2 * wd}) + b.to(y.scalar_type()).view({1, co, 1, 1, 1});
}

}  // namespace internal

namespace {

using internal::HeUniform;

constexpr int kEnc[5] = {6, 32, 64, 128, 256};

}  // namespace

VulcanVoxelImpl::VulcanVoxelImpl(uint64_t seed) {
  Rng rng(Rng::DeriveSeed(seed, 0x766f78656c));
  auto conv = [&](const std::string& name, int64_t co, int64_t ci, int64_t k) {
    Conv c;
    c.w = register_parameter(name + "_w", HeUniform(&rng, {co, ci, k, k, k}, ci * k * k * k));
    c.b = register_parameter(name + "_b", torch::zeros({co}));
    return c;
  };
  auto up = [&](const std::string& name, int64_t ci, int64_t co) {
    Conv c;
    c.w = register_parameter(name + "_w", HeUniform(&rng, {ci, co, 2, 2, 2}, ci));
    c.b = register_parameter(name + "_b", torch::zeros({co}));
    return c;
  };
  for (int i = 0; i < 4; ++i) enc_[i] = conv("enc" + std::to_string(i), kEnc[i + 1], kEnc[i], 3);
  for (int i = 0; i < 4; ++i)
    up_[i] = up("up" + std::to_string(i), kEnc[4 - i], kEnc[3 - i] == 6 ? 16 : kEnc[3 - i]);
  for (int i = 0; i < 3; ++i)
    dec_[i] = conv("dec" + std::to_string(i), kEnc[3 - i], kEnc[3 - i], 3);
  head1_ = conv("head1", 16, 16 + 6, 1);
  head2_ = conv("head2", 3, 16, 1);
}

torch::Tensor VulcanVoxelImpl::forward(const torch::Tensor& x, ConvPath path) {
  torch::Tensor skips[4];
  torch::Tensor h = x;
  for (int i = 0; i < 4; ++i) {
    skips[i] = h;
    h = torch::relu(internal::Conv3(h, enc_[i].w, enc_[i].b, 2, path));
  }
  // skips[3] is at 4^3 (128 ch), skips[2] 8^3 (64), skips[1] 16^3 (32), skips[0] the input.
  for (int i = 0; i < 3; ++i) {
    h = torch::relu(internal::Up2(h, up_[i].w, up_[i].b, path) + skips[3 - i]);
    h = torch::relu(internal::Conv3(h, dec_[i].w, dec_[i].b, 1, path));
  }
  h = torch::cat({internal::Up2(h, up_[3].w, up_[3].b, path), x}, 1);
  h = torch::relu(internal::Conv3(h, head1_.w, head1_.b, 1, path));
  return internal::Conv3(h, head2_.w, head2_.b, 1, path);
}

std::string VulcanVoxelImpl::Descriptor() {
  return "VulcanVoxel-UNet3D/v1 in6 enc(k3s2)32-64-128-256 dec(up2+skip-add,k3)128-64-32 "
         "up2-16+cat-input head(k1)22-16-3";
}

}  // namespace stowsim::model
