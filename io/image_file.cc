#include "io/image_file.h"

#include <filesystem>
#include <stdexcept>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.h"

namespace stowsim::io {

void WriteImageAtomically(const std::string& path, const cv::Mat& image) {
  std::vector<uchar> bytes;
  const std::string extension = std::filesystem::path(path).extension().string();
  if (!cv::imencode(extension, image, bytes)) {
    throw std::runtime_error("cannot write " + path + ": OpenCV cannot encode the image as " +
                             extension);
  }
  WriteBytesAtomically(path, reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

}  // namespace stowsim::io
