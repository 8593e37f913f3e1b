// Fuzz target "rgbd_camera": the camera.yaml of an RGB-D view folder (K, X_BC,
// the pod, depth_scale) through io::ReadRgbdFolder, beside a fixed 4 x 3
// rgb.png and depth.npy.
#include <cstddef>
#include <cstdint>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "io/rgbd_view.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool images_written = [] {
    const std::string dir = stowsim::fuzz::ScratchDir();
    if (!cv::imwrite(dir + "/rgb.png", cv::Mat(3, 4, CV_8UC3, cv::Scalar(10, 20, 30)))) {
      stowsim::fuzz::FailWith("rgbd_camera", "cannot write " + dir + "/rgb.png");
    }
    stowsim::io::WriteDepthNpy(dir + "/depth.npy", cv::Mat(3, 4, CV_32FC1, cv::Scalar(0.5f)));
    return true;
  }();
  (void)images_written;
  stowsim::fuzz::WriteScratch("camera.yaml", data, size);
  stowsim::fuzz::RefusesOnlyWithInputError(
      "rgbd_camera", [&] { stowsim::io::ReadRgbdFolder(stowsim::fuzz::ScratchDir()); });
  return 0;
}
