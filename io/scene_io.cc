#include "io/scene_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/rng.h"
#include "io/image_file.h"
#include "io/mesh/mesh_io.h"
#include "sim/depth_noise.h"
#include "sim/scene_config.h"

namespace stowsim::io {
namespace {

using nlohmann::json;

/// Mesh paths inside the stowsim tree are stored relative to it, so scene.json
/// does not depend on where the tree is checked out.
std::string PortablePath(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path root = fs::weakly_canonical(StowsimRoot());
  const fs::path rel = fs::path(path).lexically_relative(root);
  if (!rel.empty() && *rel.begin() != "..") return rel.string();
  return path;
}

std::string ResolveStoredPath(const std::string& path) {
  namespace fs = std::filesystem;
  if (fs::path(path).is_absolute()) return path;
  return (fs::path(StowsimRoot()) / path).string();
}

json Vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
json Vecf(const Eigen::Vector3f& v) { return json::array({v.x(), v.y(), v.z()}); }

/// Field access with the standard InputError on a missing or mistyped value.
class Reader {
 public:
  Reader(const json& j, std::string file, std::string path)
      : j_(j), file_(std::move(file)), path_(std::move(path)) {}
  const json& At(const std::string& key) const {
    if (!j_.is_object() || !j_.contains(key)) Fail(key, "(missing)", "is required");
    return j_.at(key);
  }
  Reader Sub(const std::string& key) const { return Reader(At(key), file_, Name(key)); }
  double Number(const std::string& key) const {
    const json& v = At(key);
    if (!v.is_number()) Fail(key, v.dump(), "must be a number");
    return v.get<double>();
  }
  std::string String(const std::string& key) const {
    const json& v = At(key);
    if (!v.is_string()) Fail(key, v.dump(), "must be a string");
    return v.get<std::string>();
  }
  template <size_t N>
  std::array<double, N> Array(const std::string& key) const {
    const json& v = At(key);
    if (!v.is_array() || v.size() != N)
      Fail(key, v.dump(), "must be a list of " + std::to_string(N) + " numbers");
    std::array<double, N> out{};
    for (size_t i = 0; i < N; ++i) {
      if (!v[i].is_number()) Fail(key, v.dump(), "must be a list of numbers");
      out[i] = v[i].get<double>();
    }
    return out;
  }
  Eigen::Vector3d Vec3(const std::string& key) const {
    const auto a = Array<3>(key);
    return Eigen::Vector3d(a[0], a[1], a[2]);
  }
  [[noreturn]] void Fail(const std::string& key, const std::string& value,
                         const std::string& rule) const {
    ThrowInputError(file_, Name(key), value.size() > 60 ? value.substr(0, 57) + "..." : value,
                    rule);
  }
  std::string Name(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const json& raw() const { return j_; }
  const std::string& file() const { return file_; }

 private:
  const json& j_;
  std::string file_;
  std::string path_;
};

}  // namespace

json SceneToJson(const sim::Scene& scene) {
  json j;
  j["version"] = kSceneJsonVersion;
  j["family"] = scene.family;
  j["seed"] = scene.seed;
  j["frame"] = "bin frame B: x into the bin, y left, z up; metres";
  const CameraIntrinsics& k = scene.intrinsics;
  j["camera"] = {{"width", k.width},
                 {"height", k.height},
                 {"fx", k.fx},
                 {"fy", k.fy},
                 {"cx", k.cx},
                 {"cy", k.cy},
                 {"K", {{k.fx, 0.0, k.cx}, {0.0, k.fy, k.cy}, {0.0, 0.0, 1.0}}},
                 {"X_BC", PoseToArray(scene.X_BC)},
                 {"convention", "OpenCV: x right, y down, z forward; depth is z"}};
  j["pod"] = {{"width", scene.pod.width},           {"height", scene.pod.height},
              {"depth", scene.pod.depth},           {"wall_thickness", scene.pod.wall_thickness},
              {"lip_height", scene.pod.lip_height}, {"lip_thickness", scene.pod.lip_thickness}};
  json walls;
  for (int f = 0; f < kNumWallFaces; ++f) {
    json nodes = json::array();
    for (const auto& v : scene.walls[f].vertices) nodes.push_back(Vec(v));
    walls[Name(static_cast<WallFace>(f))] = {{"nodes", nodes},
                                             {"max_deviation", scene.wall_deviation[f]}};
  }
  const int n = static_cast<int>(std::lround(std::sqrt(scene.walls[0].vertices.size())));
  j["walls"] = {
      {"grid", n},
      {"faces", walls},
      {"layout", "node (i, j) at index j * grid + i; triangles as PodGeometry::NominalWall"}};
  json items = json::array();
  for (size_t i = 0; i < scene.items.size(); ++i) {
    const sim::SceneItem& it = scene.items[i];
    items.push_back({{"id", kFirstItemId + static_cast<int>(i)},
                     {"family", it.family},
                     {"mesh", PortablePath(it.mesh_path)},
                     {"scale", Vec(it.scale)},
                     {"pose", PoseToArray(it.X_BI)},
                     {"mass", it.mass},
                     {"friction", it.friction},
                     {"color", Vecf(it.color)},
                     {"volume", it.volume}});
  }
  j["items"] = items;
  j["light"] = {{"direction_B", Vec(scene.light.direction_B)},
                {"intensity", scene.light.intensity},
                {"ambient", scene.light.ambient}};
  j["gcu"] = scene.gcu;
  json rejections = json::object();
  for (const auto& [reason, count] : scene.rejections.by_reason) rejections[reason] = count;
  j["generation"] = {{"attempts", scene.attempts},
                     {"rejections", rejections},
                     {"settle_steps", scene.settle_steps},
                     {"max_penetration", scene.max_penetration}};
  j["mask_ids"] = {{"background", kMaskBackground},
                   {"left", 1},
                   {"right", 2},
                   {"top", 3},
                   {"bottom", 4},
                   {"back", 5},
                   {"lip", kMaskLip},
                   {"first_item", kFirstItemId}};
  return j;
}

sim::Scene SceneFromJson(const json& j, const std::string& file) {
  const Reader root(j, file, "");
  const double version = root.Number("version");
  if (version != kSceneJsonVersion) {
    root.Fail("version", root.At("version").dump(),
              "this stowsim reads version " + std::to_string(kSceneJsonVersion));
  }
  sim::Scene s;
  s.family = root.String("family");
  if (!root.At("seed").is_number_unsigned())
    root.Fail("seed", root.At("seed").dump(), "must be an unsigned integer");
  s.seed = root.At("seed").get<uint64_t>();
  const Reader cam = root.Sub("camera");
  s.intrinsics.width = static_cast<int>(cam.Number("width"));
  s.intrinsics.height = static_cast<int>(cam.Number("height"));
  s.intrinsics.fx = cam.Number("fx");
  s.intrinsics.fy = cam.Number("fy");
  s.intrinsics.cx = cam.Number("cx");
  s.intrinsics.cy = cam.Number("cy");
  s.X_BC = PoseFromArray(cam.Array<7>("X_BC"));
  const Reader pod = root.Sub("pod");
  s.pod.width = pod.Number("width");
  s.pod.height = pod.Number("height");
  s.pod.depth = pod.Number("depth");
  s.pod.wall_thickness = pod.Number("wall_thickness");
  s.pod.lip_height = pod.Number("lip_height");
  s.pod.lip_thickness = pod.Number("lip_thickness");
  const Reader walls = root.Sub("walls");
  const int n = static_cast<int>(walls.Number("grid"));
  if (n < 2 || n > 256) walls.Fail("grid", std::to_string(n), "must be in [2, 256]");
  const Reader faces = walls.Sub("faces");
  for (int f = 0; f < kNumWallFaces; ++f) {
    const auto face = static_cast<WallFace>(f);
    const Reader w = faces.Sub(Name(face));
    const json& nodes = w.At("nodes");
    if (!nodes.is_array() || nodes.size() != static_cast<size_t>(n * n)) {
      w.Fail("nodes", std::to_string(nodes.size()) + " nodes",
             "must hold grid^2 = " + std::to_string(n * n));
    }
    s.walls[f] = s.pod.NominalWall(face, n);
    for (size_t k = 0; k < nodes.size(); ++k) {
      if (!nodes[k].is_array() || nodes[k].size() != 3)
        w.Fail("nodes", nodes[k].dump(), "each node must be [x, y, z]");
      s.walls[f].vertices[k] = Eigen::Vector3d(nodes[k][0].get<double>(), nodes[k][1].get<double>(),
                                               nodes[k][2].get<double>());
    }
    s.wall_deviation[f] = w.Number("max_deviation");
  }
  s.lip = s.pod.LipMesh();
  const json& items = root.At("items");
  if (!items.is_array()) root.Fail("items", items.dump(), "must be a list");
  for (size_t i = 0; i < items.size(); ++i) {
    const Reader it(items[i], file, "items[" + std::to_string(i) + "]");
    sim::SceneItem item;
    item.family = it.String("family");
    item.mesh_path = ResolveStoredPath(it.String("mesh"));
    item.scale = it.Vec3("scale");
    if (!(item.scale.minCoeff() > 0)) it.Fail("scale", it.At("scale").dump(), "must be positive");
    item.X_BI = PoseFromArray(it.Array<7>("pose"));
    item.mass = it.Number("mass");
    item.friction = it.Number("friction");
    item.color = it.Vec3("color").cast<float>();
    item.volume = it.Number("volume");
    item.mesh_I = sim::ItemMeshFromFile(item.mesh_path, item.scale);
    s.items.push_back(std::move(item));
  }
  const Reader light = root.Sub("light");
  s.light.direction_B = light.Vec3("direction_B");
  s.light.intensity = light.Number("intensity");
  s.light.ambient = light.Number("ambient");
  s.gcu = root.Number("gcu");
  const Reader gen = root.Sub("generation");
  s.attempts = static_cast<int>(gen.Number("attempts"));
  s.settle_steps = static_cast<int>(gen.Number("settle_steps"));
  s.max_penetration = gen.Number("max_penetration");
  for (const auto& [reason, count] : gen.At("rejections").items())
    s.rejections.by_reason[reason] = count.get<int>();
  return s;
}

sim::Scene LoadSceneJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) ThrowInputError(path, "file", "unreadable", "must exist and be readable");
  json j;
  try {
    in >> j;
  } catch (const json::parse_error& e) {
    ThrowInputError(path, "byte " + std::to_string(e.byte), "invalid JSON", e.what());
  }
  return SceneFromJson(j, path);
}

cv::Mat DepthToMillimetreTenths(const cv::Mat& depth_m) {
  cv::Mat out(depth_m.size(), CV_16UC1);
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* src = depth_m.ptr<float>(r);
    uint16_t* dst = out.ptr<uint16_t>(r);
    for (int c = 0; c < depth_m.cols; ++c) {
      const double units = std::round(static_cast<double>(src[c]) * 1e4);
      dst[c] = (std::isfinite(units) && units > 0 && units <= 65535.0)
                   ? static_cast<uint16_t>(units)
                   : 0;
    }
  }
  return out;
}

cv::Mat DepthFromMillimetreTenths(const cv::Mat& depth_u16) {
  cv::Mat out;
  depth_u16.convertTo(out, CV_32F, 1e-4);
  return out;
}

cv::Mat DepthPreview(const cv::Mat& depth) {
  double near_m = 0, far_m = 0;
  const cv::Mat valid = depth > 0;
  cv::minMaxLoc(depth, &near_m, &far_m, nullptr, nullptr, valid);
  cv::Mat scaled;
  const double span = std::max(far_m - near_m, 1e-6);
  depth.convertTo(scaled, CV_8U, 255.0 / span, -255.0 * near_m / span);
  cv::Mat preview;
  cv::applyColorMap(scaled, preview, cv::COLORMAP_TURBO);
  preview.setTo(cv::Scalar(0, 0, 0), ~valid);
  return preview;
}

void WriteSceneDirectory(const sim::Scene& scene, const sim::RenderOutput& view,
                         const std::string& dir) {
  std::filesystem::create_directories(dir);
  const auto png = [&](const std::string& name, const cv::Mat& image) {
    WriteImageAtomically(dir + "/" + name, image);
  };
  png("rgb.png", view.rgb);
  png("depth.png", DepthToMillimetreTenths(view.depth));
  png("mask.png", view.mask);
  png("depth_preview.png", DepthPreview(view.depth));
  std::vector<ColoredMesh> elements;
  for (int f = 0; f < kNumWallFaces; ++f)
    elements.push_back({&scene.walls[f], sim::Scene::WallColor(static_cast<WallFace>(f))});
  elements.push_back({&scene.lip, sim::Scene::LipColor()});
  std::vector<TriangleMesh> item_meshes;
  item_meshes.reserve(scene.items.size());
  for (const sim::SceneItem& item : scene.items) item_meshes.push_back(item.MeshInB());
  for (size_t i = 0; i < item_meshes.size(); ++i)
    elements.push_back({&item_meshes[i], scene.items[i].color});
  ExportPly(dir + "/scene.ply", elements);
  // scene.json last: its presence marks a complete directory.
  WriteTextAtomically(dir + "/scene.json", SceneToJson(scene).dump(1) + "\n");
}

}  // namespace stowsim::io
