#pragma once
/// @file Image files out: encoded in memory (cv::imencode, the format by the
/// path's extension), then written atomically with the write and the close
/// checked, so that a full disk fails the write naming the file and the cause,
/// as for every other file (cv::imwrite reports only true or false).
///
/// Tested in tests/faults/disk_full_test.cc and, through the scene writer,
/// tests/io/scene_io_test.cc.

#include <string>

#include <opencv2/core.hpp>

namespace stowsim::io {

/// Writes `image` to `path` (".png", ".jpg", …) atomically. Throws
/// std::runtime_error "cannot write <path>: <cause>" when the disk refuses the
/// bytes, and when OpenCV cannot encode the image in that format.
void WriteImageAtomically(const std::string& path, const cv::Mat& image);

}  // namespace stowsim::io
