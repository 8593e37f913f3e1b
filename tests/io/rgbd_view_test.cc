// View folders (io/rgbd_view.h): depth.npy round trips bit for bit and
// reads NumPy's float64 layout too; camera.yaml round trips K, X_BC and the
// pod; a depth.png is scaled by depth_scale; bad files, and images of another
// size than K was made for, are refused naming the file and field.
#include "io/rgbd_view.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/errors.h"

namespace stowsim::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string FreshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "stowsim_rgbd_view_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

/// A .npy file as numpy.save writes it: magic, version 1.0, a 2-byte header
/// length, the header dict padded with spaces to a multiple of 64, the data.
void WriteNpy(const std::string& path, const std::string& descr, const std::string& shape,
              const std::string& body, const std::string& order = "False") {
  std::string header =
      "{'descr': '" + descr + "', 'fortran_order': " + order + ", 'shape': " + shape + ", }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string data = "\x93NUMPY\x01";
  data += '\0';
  data += static_cast<char>(header.size());
  data += '\0';
  std::ofstream(path, std::ios::binary) << data << header << body;
}

std::string ReadError(const std::function<void()>& read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

/// A 4 x 3 view: rgb.png, depth.npy and camera.yaml.
std::string SmallView(const std::string& name) {
  const std::string dir = FreshDir(name);
  cv::Mat rgb(3, 4, CV_8UC3, cv::Scalar(10, 20, 30));
  EXPECT_TRUE(cv::imwrite(dir + "/rgb.png", rgb));
  cv::Mat depth(3, 4, CV_32FC1, cv::Scalar(0.5f));
  depth.at<float>(1, 2) = 0.0f;
  WriteDepthNpy(dir + "/depth.npy", depth);
  CameraIntrinsics k;
  k.width = 4;
  k.height = 3;
  k.fx = k.fy = 3.25;
  k.cx = 1.5;
  k.cy = 1.0;
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  X_BC.translation() = Eigen::Vector3d(-0.34, 0.01, 0.21);
  X_BC.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
  PodGeometry pod;
  pod.width = 0.2512345678901;
  WriteRgbdCamera(dir, k, X_BC, pod);
  return dir;
}

TEST(RgbdViewTest, RefusesImagesOfAnotherSizeThanKWasMadeFor) {
  // K of a 4 x 3 view with images of twice its size: the principal point
  // (1.5, 1) is 2 px from the 8 x 6 image's centre, more than 20 % of 8 px.
  const std::string dir = SmallView("double");
  EXPECT_TRUE(cv::imwrite(dir + "/rgb.png", cv::Mat(6, 8, CV_8UC3, cv::Scalar(1, 2, 3))));
  WriteDepthNpy(dir + "/depth.npy", cv::Mat(6, 8, CV_32FC1, cv::Scalar(0.5f)));
  EXPECT_EQ(ReadError([&] { ReadRgbdFolder(dir); }),
            dir +
                "/rgb.png: size = 8 x 6, must be the size K was made for: its principal point "
                "(1.5, 1) must lie within 20% of the image size from its centre");
  // Within 20 %: a view one pixel wider reads, K's numbers as they are.
  EXPECT_TRUE(cv::imwrite(dir + "/rgb.png", cv::Mat(3, 5, CV_8UC3, cv::Scalar(1, 2, 3))));
  WriteDepthNpy(dir + "/depth.npy", cv::Mat(3, 5, CV_32FC1, cv::Scalar(0.5f)));
  const RgbdView view = ReadRgbdFolder(dir);
  EXPECT_EQ(view.intrinsics.width, 5);
  EXPECT_EQ(view.intrinsics.cx, 1.5);
  EXPECT_EQ(view.intrinsics.fy, 3.25);
}

TEST(RgbdViewTest, DepthNpyRoundTripsBitForBit) {
  const std::string dir = FreshDir("round");
  cv::Mat depth(5, 7, CV_32FC1);
  for (int i = 0; i < 35; ++i) depth.ptr<float>()[i] = 0.1f + 0.0137f * static_cast<float>(i);
  WriteDepthNpy(dir + "/d.npy", depth);
  const cv::Mat back = ReadDepthNpy(dir + "/d.npy");
  ASSERT_EQ(back.size(), depth.size());
  EXPECT_EQ(std::memcmp(back.data, depth.data, 35 * sizeof(float)), 0);
  // numpy.save's header is padded so the data starts at a multiple of 64.
  EXPECT_EQ(fs::file_size(dir + "/d.npy"), 128u + 35 * sizeof(float));
}

TEST(RgbdViewTest, ReadsFloat64AndRefusesOtherArrays) {
  const std::string dir = FreshDir("float64");
  const double values[6] = {0.25, 0.5, 0.75, 1.0, 1.25, 1.5};
  WriteNpy(dir + "/f8.npy", "<f8", "(2, 3)",
           std::string(reinterpret_cast<const char*>(values), sizeof values));
  const cv::Mat m = ReadDepthNpy(dir + "/f8.npy");
  ASSERT_EQ(m.rows, 2);
  ASSERT_EQ(m.cols, 3);
  EXPECT_EQ(m.at<float>(1, 2), 1.5f);

  WriteNpy(dir + "/i4.npy", "<i4", "(2, 3)", std::string(24, '\0'));
  EXPECT_EQ(ReadError([&] { ReadDepthNpy(dir + "/i4.npy"); }),
            dir + "/i4.npy: descr = <i4, must be '<f4' or '<f8' (float32 or float64 metres)");
  WriteNpy(dir + "/3d.npy", "<f4", "(2, 3, 1)", std::string(24, '\0'));
  EXPECT_THAT(ReadError([&] { ReadDepthNpy(dir + "/3d.npy"); }),
              HasSubstr("shape = (2, 3, 1), must be (height, width), a 2-D array"));
  WriteNpy(dir + "/f.npy", "<f4", "(2, 3)", std::string(24, '\0'), "True");
  EXPECT_THAT(ReadError([&] { ReadDepthNpy(dir + "/f.npy"); }),
              HasSubstr("fortran_order = True, must be False"));
  WriteNpy(dir + "/short.npy", "<f4", "(2, 3)", std::string(20, '\0'));
  EXPECT_THAT(ReadError([&] { ReadDepthNpy(dir + "/short.npy"); }),
              HasSubstr("size = 20 bytes, must be 24 for shape (2, 3)"));
  std::ofstream(dir + "/text.npy") << "hello";
  EXPECT_THAT(ReadError([&] { ReadDepthNpy(dir + "/text.npy"); }), HasSubstr("must be a .npy"));
}

TEST(RgbdViewTest, CameraYamlRoundTripsAndNonFiniteDepthIsNoReturn) {
  const std::string dir = SmallView("camera");
  {  // A NaN pixel reads as no return.
    cv::Mat depth = ReadDepthNpy(dir + "/depth.npy");
    depth.at<float>(0, 0) = std::nanf("");
    WriteDepthNpy(dir + "/depth.npy", depth);
  }
  const RgbdView view = ReadRgbdFolder(dir);
  EXPECT_EQ(view.intrinsics.width, 4);
  EXPECT_EQ(view.intrinsics.fx, 3.25);
  EXPECT_EQ(view.intrinsics.cy, 1.0);
  EXPECT_EQ(view.pod.width, 0.2512345678901);
  EXPECT_EQ(view.pod.lip_height, PodGeometry().lip_height);
  EXPECT_TRUE(view.X_BC.translation() == Eigen::Vector3d(-0.34, 0.01, 0.21));
  EXPECT_LT(
      (view.X_BC.linear() - Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).matrix())
          .norm(),
      1e-12);
  EXPECT_TRUE(view.mask.empty());
  EXPECT_EQ(view.depth.at<float>(0, 0), 0.0f);
  EXPECT_EQ(view.depth.at<float>(1, 2), 0.0f);
  EXPECT_EQ(view.depth.at<float>(2, 3), 0.5f);
}

TEST(RgbdViewTest, ADepthPngIsScaledByDepthScale) {
  const std::string dir = SmallView("png");
  fs::remove(dir + "/depth.npy");
  ASSERT_TRUE(cv::imwrite(dir + "/depth.png", cv::Mat(3, 4, CV_16UC1, cv::Scalar(5000))));
  EXPECT_FLOAT_EQ(ReadRgbdFolder(dir).depth.at<float>(1, 1), 0.5f);  // 0.1 mm units
  std::ofstream(dir + "/camera.yaml", std::ios::app) << "depth_scale: 0.001\n";
  EXPECT_FLOAT_EQ(ReadRgbdFolder(dir).depth.at<float>(1, 1), 5.0f);  // millimetres
  ASSERT_TRUE(cv::imwrite(dir + "/depth.png", cv::Mat(3, 4, CV_8UC1, cv::Scalar(5))));
  EXPECT_THAT(ReadError([&] { ReadRgbdFolder(dir); }),
              HasSubstr(dir + "/depth.png: type = 8-bit, must be a 16-bit single-channel"));
}

TEST(RgbdViewTest, RefusesBadCameraFilesNamingTheField) {
  const std::string dir = SmallView("bad");
  const auto with = [&](const std::string& from, const std::string& to) {
    std::ifstream in(dir + "/camera.yaml");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    in.close();
    const std::string saved = text;
    text.replace(text.find(from), from.size(), to);
    std::ofstream(dir + "/camera.yaml") << text;
    const std::string error = ReadError([&] { ReadRgbdFolder(dir); });
    std::ofstream(dir + "/camera.yaml") << saved;
    return error;
  };
  EXPECT_EQ(
      with("K: [3.25, 0, 1.5, 0, 3.25, 1, 0, 0, 1]", "K: [3.25, 1, 1.5, 0, 3.25, 1, 0, 0, 1]"),
      dir +
          "/camera.yaml: K = [3.25, 1, 1.5, 0, 3.25, 1, 0, 0, 1], must be [fx, 0, cx, 0, "
          "fy, cy, 0, 0, 1] with fx, fy > 0");
  EXPECT_THAT(
      with("K: [3.25, 0, 1.5, 0, 3.25, 1, 0, 0, 1]", "K: [3.25, 0, 1.5]"),
      HasSubstr("camera.yaml: K = [3.25, 0, 1.5], must be [fx, 0, cx, 0, fy, cy, 0, 0, 1]"));
  EXPECT_THAT(with("  width:", "  wide:"), HasSubstr("camera.yaml: pod.wide"));
  EXPECT_THAT(with("  depth: 0.28", "  depth: -0.28"), HasSubstr("pod.depth = -0.28"));
  fs::remove(dir + "/camera.yaml");
  EXPECT_EQ(ReadError([&] { ReadRgbdFolder(dir); }),
            dir + "/camera.yaml: file = (missing), must hold the view's K, X_BC and pod");
}

}  // namespace
}  // namespace stowsim::io
