#pragma once
/// @file The two execution paths of VulcanVoxel's layers (model/vulcan_voxel.h),
/// one function per layer kind, so that tests can compare the paths layer by
/// layer.

#include <torch/torch.h>

#include "model/vulcan_voxel.h"

namespace stowsim::model::internal {

/// Whether kOneDnn calls oneDNN directly for `x`: on CPU, unless CPU autocast
/// is on (bf16 training steps, model/precision.h), which at::conv3d and
/// at::conv2d are on the list of and at::mkldnn_convolution is not.
bool DirectOneDnn(const torch::Tensor& x, ConvPath path);

/// k x k x k convolution (k = w.size(2), padding k / 2) with `stride`;
/// w is [C_out, C_in, k, k, k]. kOneDnn calls at::mkldnn_convolution where
/// DirectOneDnn says so, else at::conv3d.
torch::Tensor Conv3(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b,
                    int stride, ConvPath path);

/// 2x2x2 stride-2 transposed convolution; w is [C_in, C_out, 2, 2, 2] (torch
/// layout). kOneDnn runs it on CPU as one matrix product (kernel = stride, so
/// outputs do not overlap).
torch::Tensor Up2(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b,
                  ConvPath path);

}  // namespace stowsim::model::internal
