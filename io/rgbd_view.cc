#include "io/rgbd_view.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.h"
#include "core/config_reader.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "io/internal/camera_matrix.h"

namespace stowsim::io {
namespace {

namespace fs = std::filesystem;

constexpr char kNpyMagic[] = "\x93NUMPY";
constexpr size_t kNpyMagicSize = 6;

using internal::ShortestNumber;

/// The value of `key` in a .npy header dict ("{'descr': '<f4', ...}"): the
/// text after "'key':" up to the next top-level comma or the closing brace.
std::string HeaderValue(const std::string& header, const std::string& key) {
  const size_t at = header.find("'" + key + "'");
  if (at == std::string::npos) return "";
  size_t from = header.find(':', at);
  if (from == std::string::npos) return "";
  ++from;
  int depth = 0;
  size_t to = from;
  for (; to < header.size(); ++to) {
    const char c = header[to];
    if (c == '(') ++depth;
    if (c == ')') --depth;
    if (depth == 0 && (c == ',' || c == '}')) break;
  }
  std::string v = header.substr(from, to - from + (header[to] == ')' ? 1 : 0));
  const size_t b = v.find_first_not_of(" '"), e = v.find_last_not_of(" '");
  return b == std::string::npos ? "" : v.substr(b, e - b + 1);
}

cv::Mat ReadImage(const std::string& path, int flags, const char* what) {
  if (!fs::exists(path))
    ThrowInputError(path, "file", "(missing)", std::string("must hold ") + what);
  const cv::Mat m = cv::imread(path, flags);
  if (m.empty()) ThrowInputError(path, "file", "(unreadable)", std::string("must be ") + what);
  return m;
}

std::string SizeText(const cv::Mat& m) {
  return std::to_string(m.cols) + " x " + std::to_string(m.rows);
}

}  // namespace

cv::Mat ReadDepthNpy(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInputError(path, "file", "(unreadable)", "must be a .npy array");
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (data.size() < kNpyMagicSize + 4 || data.compare(0, kNpyMagicSize, kNpyMagic) != 0) {
    ThrowInputError(path, "header", "(no \\x93NUMPY magic)", "must be a .npy file (numpy.save)");
  }
  const int major = static_cast<uint8_t>(data[6]);
  size_t header_size = 0, header_start = 0;
  if (major == 1) {
    header_size = static_cast<uint8_t>(data[8]) | static_cast<uint8_t>(data[9]) << 8;
    header_start = 10;
  } else if (major == 2 || major == 3) {
    if (data.size() < 12) ThrowInputError(path, "header", "(truncated)", "must be a .npy file");
    for (int i = 3; i >= 0; --i) header_size = header_size << 8 | static_cast<uint8_t>(data[8 + i]);
    header_start = 12;
  } else {
    ThrowInputError(path, "version", std::to_string(major), "must be .npy format 1, 2 or 3");
  }
  if (header_start + header_size > data.size()) {
    ThrowInputError(path, "header", "(truncated)", "must be a .npy file");
  }
  const std::string header = data.substr(header_start, header_size);
  const std::string descr = HeaderValue(header, "descr");
  const size_t element = descr == "<f4" ? 4 : descr == "<f8" ? 8 : 0;
  if (element == 0) {
    ThrowInputError(path, "descr", descr, "must be '<f4' or '<f8' (float32 or float64 metres)");
  }
  if (HeaderValue(header, "fortran_order") != "False") {
    ThrowInputError(path, "fortran_order", HeaderValue(header, "fortran_order"),
                    "must be False (a C-order array)");
  }
  const std::string shape = HeaderValue(header, "shape");
  long long rows = -1, cols = -1;
  char tail = 0;
  if (std::sscanf(shape.c_str(), "(%lld, %lld%c", &rows, &cols, &tail) != 3 || tail != ')' ||
      rows <= 0 || cols <= 0 || rows > 100000 || cols > 100000) {
    ThrowInputError(path, "shape", shape, "must be (height, width), a 2-D array");
  }
  const size_t count = static_cast<size_t>(rows) * static_cast<size_t>(cols);
  const size_t body = header_start + header_size;
  if (data.size() - body != count * element) {
    ThrowInputError(path, "size", std::to_string(data.size() - body) + " bytes",
                    "must be " + std::to_string(count * element) + " for shape " + shape);
  }
  cv::Mat out(static_cast<int>(rows), static_cast<int>(cols), CV_32FC1);
  float* dst = out.ptr<float>();
  for (size_t i = 0; i < count; ++i) {
    if (element == 4) {
      std::memcpy(&dst[i], data.data() + body + 4 * i, 4);
    } else {
      double v;
      std::memcpy(&v, data.data() + body + 8 * i, 8);
      dst[i] = static_cast<float>(v);
    }
  }
  return out;
}

void WriteDepthNpy(const std::string& path, const cv::Mat& depth_m) {
  CV_Assert(depth_m.type() == CV_32FC1 && depth_m.isContinuous());
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" +
                       std::to_string(depth_m.rows) + ", " + std::to_string(depth_m.cols) + "), }";
  // Magic, version, 2-byte length, header and '\n' padded to a multiple of 64.
  while ((kNpyMagicSize + 4 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string data(kNpyMagic, kNpyMagicSize);
  data += '\x01';
  data += '\x00';
  data += static_cast<char>(header.size() & 0xff);
  data += static_cast<char>(header.size() >> 8);
  data += header;
  data.append(reinterpret_cast<const char*>(depth_m.data), depth_m.total() * sizeof(float));
  WriteTextAtomically(path, data);
}

void WriteRgbdCamera(const std::string& dir, const CameraIntrinsics& k,
                     const Eigen::Isometry3d& X_BC, const PodGeometry& pod) {
  const std::array<double, 7> X = PoseToArray(X_BC);
  std::ostringstream out;
  out << "# One RGB-D view (io/rgbd_view.h; docs/predictions.md, \"Your own images\").\n"
      << "# K row-major, pixel centres at integers; X_BC the camera pose in the bin frame B\n"
      << "# [x, y, z, qw, qx, qy, qz] (m); the pod's interior box and lip (m).\n"
      << "K: [" << ShortestNumber(k.fx) << ", 0, " << ShortestNumber(k.cx) << ", 0, "
      << ShortestNumber(k.fy) << ", " << ShortestNumber(k.cy) << ", 0, 0, 1]\n"
      << "X_BC: [";
  for (size_t i = 0; i < X.size(); ++i) out << (i ? ", " : "") << ShortestNumber(X[i]);
  out << "]\n"
      << "pod:\n"
      << "  width: " << ShortestNumber(pod.width) << "\n"
      << "  height: " << ShortestNumber(pod.height) << "\n"
      << "  depth: " << ShortestNumber(pod.depth) << "\n"
      << "  wall_thickness: " << ShortestNumber(pod.wall_thickness) << "\n"
      << "  lip_height: " << ShortestNumber(pod.lip_height) << "\n"
      << "  lip_thickness: " << ShortestNumber(pod.lip_thickness) << "\n"
      << "# depth_scale (not given: depth.npy is read in metres, or without it depth.png in\n"
      << "# 0.0001 m units) would be the metres per unit of the depth file read.\n";
  WriteTextAtomically(dir + "/camera.yaml", out.str());
}

namespace {

/// camera.yaml's K, checked to be [fx, 0, cx, 0, fy, cy, 0, 0, 1] with fx, fy > 0.
std::vector<double> ReadK(const ConfigNode& yaml) {
  const std::vector<double> K = yaml.Numbers("K", 9, "[fx, 0, cx, 0, fy, cy, 0, 0, 1]");
  if (K[1] != 0 || K[3] != 0 || K[6] != 0 || K[7] != 0 || K[8] != 1 || !(K[0] > 0) || !(K[4] > 0)) {
    std::string value = "[";
    for (size_t i = 0; i < K.size(); ++i) value += (i ? ", " : "") + ShortestNumber(K[i]);
    yaml.Fail("K", value + "]", "must be [fx, 0, cx, 0, fy, cy, 0, 0, 1] with fx, fy > 0");
  }
  return K;
}

/// camera.yaml's X_BC (pose of the camera C in the pod B), [x, y, z, qw, qx, qy, qz].
Eigen::Isometry3d ReadX_BC(const ConfigNode& yaml) {
  const std::vector<double> X = yaml.Numbers("X_BC", 7, "[x, y, z, qw, qx, qy, qz]");
  if (!(Eigen::Vector4d(X[3], X[4], X[5], X[6]).norm() > 1e-9)) {
    yaml.Fail("X_BC",
              "[... " + ShortestNumber(X[3]) + ", " + ShortestNumber(X[4]) + ", " +
                  ShortestNumber(X[5]) + ", " + ShortestNumber(X[6]) + "]",
              "the quaternion [qw, qx, qy, qz] must not be zero");
  }
  return PoseFromArray({X[0], X[1], X[2], X[3], X[4], X[5], X[6]});
}

/// camera.yaml's pod: width, height and depth, the others defaulting to the
/// nominal pod's; each in [1e-4, 10] m.
PodGeometry ReadPod(const ConfigNode& yaml) {
  const ConfigNode pod = yaml.Child("pod");
  pod.RequireKnownKeys(
      {"width", "height", "depth", "wall_thickness", "lip_height", "lip_thickness"});
  const PodGeometry nominal;
  PodGeometry out;
  out.width = pod.Double("width");
  out.height = pod.Double("height");
  out.depth = pod.Double("depth");
  out.wall_thickness = pod.Double("wall_thickness", nominal.wall_thickness);
  out.lip_height = pod.Double("lip_height", nominal.lip_height);
  out.lip_thickness = pod.Double("lip_thickness", nominal.lip_thickness);
  for (const auto& [key, v] : {std::pair<const char*, double>{"width", out.width},
                               {"height", out.height},
                               {"depth", out.depth},
                               {"wall_thickness", out.wall_thickness},
                               {"lip_height", out.lip_height},
                               {"lip_thickness", out.lip_thickness}}) {
    pod.RequireInRange(key, v, 1e-4, 10.0);
  }
  return out;
}

/// The view's depth in metres from depth.npy, else depth.png, times
/// camera.yaml's depth_scale: metres per unit of the depth file read (default
/// 1 for depth.npy, 0.0001 for depth.png). Returns the file read.
std::string ReadDepth(const std::string& dir, const ConfigNode& yaml, cv::Mat* depth) {
  const std::string npy = dir + "/depth.npy", png = dir + "/depth.png";
  if (fs::exists(npy)) {
    *depth = ReadDepthNpy(npy);
    const double scale = yaml.Double("depth_scale", 1.0);
    yaml.RequireInRange("depth_scale", scale, 1e-9, 1e3);
    if (scale != 1.0) *depth *= scale;
    return npy;
  }
  const cv::Mat raw = ReadImage(png, cv::IMREAD_UNCHANGED, "a 16-bit depth image");
  if (raw.type() != CV_16UC1) {
    ThrowInputError(png, "type", raw.channels() == 1 ? "8-bit" : "colour",
                    "must be a 16-bit single-channel depth image (or give depth.npy)");
  }
  const double scale = yaml.Double("depth_scale", 0.0001);
  yaml.RequireInRange("depth_scale", scale, 1e-9, 1e3);
  raw.convertTo(*depth, CV_32F, scale);
  return png;
}

/// mask.png, an 8-bit single-channel instance mask; empty where there is none.
cv::Mat ReadMask(const std::string& mask) {
  if (!fs::exists(mask)) return cv::Mat();
  cv::Mat m = ReadImage(mask, cv::IMREAD_UNCHANGED, "an 8-bit instance mask");
  if (m.type() != CV_8UC1) {
    ThrowInputError(mask, "type", std::to_string(m.channels()) + " channel(s)",
                    "must be an 8-bit single-channel instance mask");
  }
  return m;
}

/// Non-finite and negative depths are no return (0); refuses a depth with no return at all.
void ClearNoReturns(const std::string& depth_file, cv::Mat* depth) {
  int returns = 0;
  for (int r = 0; r < depth->rows; ++r) {
    float* row = depth->ptr<float>(r);
    for (int c = 0; c < depth->cols; ++c) {
      if (!std::isfinite(row[c]) || row[c] < 0) row[c] = 0;
      returns += row[c] > 0;
    }
  }
  if (returns == 0) {
    ThrowInputError(depth_file, "depth", "(no return)", "must hold at least one finite depth > 0");
  }
}

}  // namespace

RgbdView ReadRgbdFolder(const std::string& dir) {
  if (!fs::is_directory(dir)) {
    ThrowInputError(dir, "directory", "(missing)",
                    "must be a folder with rgb.png, depth.npy or depth.png, and camera.yaml");
  }
  RgbdView view;
  const std::string camera = dir + "/camera.yaml";
  if (!fs::exists(camera)) {
    ThrowInputError(camera, "file", "(missing)", "must hold the view's K, X_BC and pod");
  }
  const ConfigNode yaml = ConfigNode::LoadFile(camera);
  yaml.RequireKnownKeys({"K", "X_BC", "pod", "depth_scale"});
  const std::vector<double> K = ReadK(yaml);
  view.X_BC = ReadX_BC(yaml);
  view.pod = ReadPod(yaml);

  view.rgb = ReadImage(dir + "/rgb.png", cv::IMREAD_COLOR, "an 8-bit colour image");
  const std::string depth_file = ReadDepth(dir, yaml, &view.depth);
  const std::string mask = dir + "/mask.png";
  view.mask = ReadMask(mask);
  for (const auto& [file, image] :
       {std::pair<std::string, const cv::Mat*>{depth_file, &view.depth}, {mask, &view.mask}}) {
    if (!image->empty() && image->size() != view.rgb.size()) {
      ThrowInputError(file, "size", SizeText(*image), "must be rgb.png's " + SizeText(view.rgb));
    }
  }
  view.intrinsics =
      internal::IntrinsicsOfImage(K.data(), view.rgb.cols, view.rgb.rows, dir + "/rgb.png", "size");
  ClearNoReturns(depth_file, &view.depth);
  return view;
}

}  // namespace stowsim::io
