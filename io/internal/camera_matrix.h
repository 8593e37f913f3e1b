#pragma once
/// @file The camera of a stored K and the image it came with: one check for
/// the shard reader (io/dataset.cc) and the RGB-D view reader (io/rgbd_view.cc).
///
/// Tested in tests/io/dataset_test.cc and tests/io/rgbd_view_test.cc.

#include <string>

#include "core/camera.h"

namespace stowsim::io::internal {

/// The intrinsics of the row-major 3 x 3 camera matrix `K` (fx, 0, cx; 0, fy,
/// cy; 0, 0, 1) for an image of `width` x `height` pixels. An image of another
/// size than K was made for (say half or double) puts the principal point far
/// from the image centre: throws InputError "<file>: <field> = <w> x <h>, must
/// be the size K was made for: …" when it lies more than 20 % of the image size
/// from the centre.
/// The shortest text that reads back as `v` exactly: how camera.yaml writes
/// K (io/rgbd_view.cc) and how the refusals here show it.
std::string ShortestNumber(double v);

CameraIntrinsics IntrinsicsOfImage(const double* K, int width, int height, const std::string& file,
                                   const std::string& field);

}  // namespace stowsim::io::internal
