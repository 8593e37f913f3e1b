#include "model/student.h"

#include <string>

#include "model/internal/conv_paths.h"
#include "model/lifting.h"
#include "model/loss.h"

namespace stowsim::model {
namespace {

namespace nn = torch::nn;

constexpr int64_t kTokenDims = 32;

}  // namespace

StudentNetImpl::StudentNetImpl() {
  struct Layer {
    int64_t in, out, k, stride;
  };
  constexpr Layer image[kImageLayers] = {{3, 24, 3, 2},  {24, 48, 3, 2}, {48, 48, 3, 1},
                                         {48, 96, 3, 2}, {96, 96, 3, 1}, {96, kTokenDims, 1, 1}};
  for (int i = 0; i < kImageLayers; ++i) {
    const Layer& l = image[i];
    image_[i] = register_module(
        "image" + std::to_string(i),
        nn::Conv2d(nn::Conv2dOptions(l.in, l.out, l.k).stride(l.stride).padding(l.k / 2)));
  }
  outside_ = register_parameter("outside", torch::zeros({kTokenDims}));
  geometry_ =
      register_module("geometry", nn::Conv3d(nn::Conv3dOptions(kLiftFeatures, kTokenDims, 1)));
  constexpr Layer volume[3] = {{kTokenDims, 64, 3, 2}, {64, 64, 3, 1}, {kTokenDims, 32, 3, 1}};
  for (int i = 0; i < 3; ++i) {
    const Layer& l = volume[i];
    conv_[i] = register_module(
        "conv" + std::to_string(i),
        nn::Conv3d(nn::Conv3dOptions(l.in, l.out, l.k).stride(l.stride).padding(l.k / 2)));
  }
  up_[0] = register_module(
      "up0", nn::ConvTranspose3d(nn::ConvTranspose3dOptions(64, kTokenDims, 2).stride(2)));
  up_[1] =
      register_module("up1", nn::ConvTranspose3d(nn::ConvTranspose3dOptions(32, 16, 2).stride(2)));
  head_ = register_module("head", nn::Conv3d(nn::Conv3dOptions(16, 1, 1)));
}

torch::Tensor StudentNetImpl::forward(const torch::Tensor& rgb, const torch::Tensor& lift,
                                      const torch::Tensor& features, ConvPath path) {
  auto conv = [&](const nn::Conv3d& c, const torch::Tensor& h, int stride) {
    return internal::Conv3(h, c->weight, c->bias, stride, path);
  };
  auto up = [&](const nn::ConvTranspose3d& u, const torch::Tensor& h) {
    return internal::Up2(h, u->weight, u->bias, path);
  };
  // The image convolutions on the same two paths as the volume's
  // (model/vulcan_voxel.h): oneDNN direct on CPU for kOneDnn.
  auto conv2 = [&](nn::Conv2d& c, const torch::Tensor& x) {
    if (internal::DirectOneDnn(x, path)) {
      const int64_t s = c->options.stride()->at(0), p = c->weight.size(2) / 2;
      return at::mkldnn_convolution(x.contiguous(), c->weight, c->bias, {p, p}, {s, s}, {1, 1}, 1);
    }
    return c->forward(x);
  };
  const int64_t n = rgb.size(0);
  torch::Tensor h = rgb;
  for (int i = 0; i < kImageLayers; ++i) h = torch::relu(conv2(image_[i], h));
  // Tokens [N, C, 256] and the outside token as patch kPatchCount.
  const torch::Tensor tokens =
      torch::cat({h.flatten(2), outside_.view({1, kTokenDims, 1}).expand({n, kTokenDims, 1})}, 2);
  const torch::Tensor index = lift.view({n, 1, kLiftCells}).expand({n, kTokenDims, kLiftCells});
  const torch::Tensor lifted =
      torch::gather(tokens, 2, index).view({n, kTokenDims, kLiftGrid, kLiftGrid, kLiftGrid});
  const torch::Tensor v0 = torch::relu(lifted + conv(geometry_, features, 1));
  torch::Tensor e = torch::relu(conv(conv_[0], v0, 2));
  e = torch::relu(conv(conv_[1], e, 1));
  torch::Tensor u = torch::relu(up(up_[0], e) + v0);
  u = torch::relu(conv(conv_[2], u, 1));
  return conv(head_, torch::relu(up(up_[1], u)), 1);
}

torch::Tensor DistillLoss(const torch::Tensor& logits, const torch::Tensor& teacher,
                          const torch::Tensor& truth, double lambda) {
  const torch::Tensor mask = torch::ones({logits.size(0), 1}, logits.options());
  return lambda * MaskedLoss(logits, teacher, mask) +
         (1 - lambda) * MaskedLoss(logits, truth, mask);
}

}  // namespace stowsim::model
