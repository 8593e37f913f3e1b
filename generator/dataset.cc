#include "generator/dataset.h"

#include "core/voxel_grid.h"

#include <xxhash.h>

#include <algorithm>
#include <array>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <regex>
#include <set>
#include <stdexcept>
#include <tuple>
#include <type_traits>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "generator/internal/hdf5_file.h"
#include "sim/scene_io.h"

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "the content-hash byte stream is defined little-endian; add byte swapping");

namespace stowsim::generator {
namespace {

using internal::Hdf5Error;
using internal::Hdf5Session;
using internal::Node;
using nlohmann::json;

constexpr char kFormat[] = "stowsim-shard";
/// Prefix of the content-hash stream; bump with any change to the stream.
constexpr char kHashDomain[] = "stowsim-episode-v1";
/// Episode groups are named by 8 decimal digits so that name order is index order.
constexpr uint64_t kMaxEpisodeIndex = 99999999;
constexpr int kMaxShardCount = 99999;
/// Image compression: gzip level 4, one chunk per image (docs/dataset.md). No
/// shuffle filter: on rendered depth (many zero pixels) it compresses worse.
constexpr internal::Storage kImageStorage{true, 4, false};

/// The affordance table: gzip with the shuffle filter (its doubles sit on a
/// 1 cm / 10 degree grid, so byte planes compress well).
constexpr internal::Storage kTableStorage{true, 4, true};

/// One row of the `affordances` table, as a C struct for the compound type.
struct AffordanceRow {
  int8_t strategy;
  double y, z, roll, extension, extension_min, extension_max, cost;
  int32_t mode;
};

internal::CompoundType AffordanceType() {
  using internal::Scalar;
  return internal::CompoundType(
      sizeof(AffordanceRow),
      {{"strategy", offsetof(AffordanceRow, strategy), Scalar::kInt8},
       {"y", offsetof(AffordanceRow, y), Scalar::kFloat64},
       {"z", offsetof(AffordanceRow, z), Scalar::kFloat64},
       {"roll", offsetof(AffordanceRow, roll), Scalar::kFloat64},
       {"extension", offsetof(AffordanceRow, extension), Scalar::kFloat64},
       {"extension_min", offsetof(AffordanceRow, extension_min), Scalar::kFloat64},
       {"extension_max", offsetof(AffordanceRow, extension_max), Scalar::kFloat64},
       {"cost", offsetof(AffordanceRow, cost), Scalar::kFloat64},
       {"mode", offsetof(AffordanceRow, mode), Scalar::kInt32}});
}

/// Everything stored for one episode except its hash, in the file's
/// representation (poses as 7 numbers, the scene as JSON text) but with images
/// in memory order (BGR). ContentHash hashes this; the reader rebuilds it from
/// the file's bytes, so verification never depends on a pose or JSON round trip.
struct StoredEpisode {
  uint64_t index = 0, seed = 0;
  std::string scene_json;
  // Numeric copies of the scene for h5py users (derived from the scene).
  std::array<double, 9> K{};
  std::array<double, 7> X_BC{};
  std::vector<double> item_pose, item_scale;  // N x 7, N x 3
  std::vector<std::string> item_mesh, item_family;
  uint64_t wall_nodes_per_face = 0;
  std::vector<double> wall_nodes;  // 5 x n^2 x 3
  double gcu = 0;
  int32_t rejections = 0;
  // Observation.
  cv::Mat rgb, depth, mask;  // BGR CV_8UC3, CV_32FC1, CV_8UC1 (or empty)
  // Label.
  int32_t strategy = 0;
  std::vector<std::string> primitive;
  std::vector<double> trajectory_pose, trajectory_extension;  // T x 7, T
  int32_t critical_step = 0;
  double production_cost = 0;
  std::vector<AffordanceRow> affordances;
  // Perception (optional group).
  bool has_perception = false;
  uint64_t recon_nodes_per_face = 0;
  std::vector<double> recon_wall_nodes;        // 5 x n^2 x 3
  std::vector<double> recon_vertices;          // V x 3, all objects
  std::vector<int32_t> recon_triangles;        // F x 3, indices into each object's own vertices
  std::vector<int32_t> recon_vertex_count, recon_triangle_count, recon_object_id;  // per object
  std::vector<uint8_t> voxel_occupy, voxel_object, voxel_blade;  // 32^3 each
  // Physics replay of the production trajectory (optional group).
  bool has_replay = false;
  validator::ReplayResult replay;
};

std::string EpisodeName(uint64_t index) {
  char name[32];
  std::snprintf(name, sizeof(name), "%08" PRIu64, index);
  return name;
}

void AppendPose(const Eigen::Isometry3d& X, std::vector<double>* out) {
  const std::array<double, 7> a = PoseToArray(X);
  out->insert(out->end(), a.begin(), a.end());
}

void CheckImage(const cv::Mat& image, int type, const char* name, const cv::Size& size) {
  if (image.empty()) return;
  if (image.type() != type || image.dims != 2) {
    throw std::invalid_argument(std::string("episode ") + name + " has the wrong OpenCV type");
  }
  if (image.size() != size) {
    throw std::invalid_argument(std::string("episode ") + name + " differs in size from rgb");
  }
}

/// The stored form of an episode. Throws std::invalid_argument when the
/// episode cannot be stored (wrong image types, ragged wall grids, …).
StoredEpisode Store(const Episode& e) {
  StoredEpisode s;
  s.index = e.index;
  s.seed = e.seed;
  const json scene = sim::SceneToJson(e.scene);
  s.scene_json = scene.dump();
  const Eigen::Matrix3d K = e.scene.intrinsics.K();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) s.K[3 * r + c] = K(r, c);
  s.X_BC = PoseToArray(e.scene.X_BC);
  for (size_t i = 0; i < e.scene.items.size(); ++i) {
    const sim::SceneItem& item = e.scene.items[i];
    AppendPose(item.X_BI, &s.item_pose);
    s.item_scale.insert(s.item_scale.end(), {item.scale.x(), item.scale.y(), item.scale.z()});
    // The JSON's portable (stowsim-root relative) mesh path, not this machine's.
    s.item_mesh.push_back(scene.at("items").at(i).at("mesh").get<std::string>());
    s.item_family.push_back(item.family);
  }
  s.wall_nodes_per_face = e.scene.walls[0].vertices.size();
  for (const TriangleMesh& wall : e.scene.walls) {
    if (wall.vertices.size() != s.wall_nodes_per_face) {
      throw std::invalid_argument("episode walls have different node counts");
    }
    for (const Eigen::Vector3d& v : wall.vertices)
      s.wall_nodes.insert(s.wall_nodes.end(), {v.x(), v.y(), v.z()});
  }
  s.gcu = e.scene.gcu;
  s.rejections = e.scene.rejections.Total();

  CheckImage(e.rgb, CV_8UC3, "rgb", e.rgb.size());
  CheckImage(e.depth, CV_32FC1, "depth", e.rgb.size());
  CheckImage(e.mask, CV_8UC1, "mask", e.rgb.size());
  if (e.rgb.empty() != e.depth.empty() || e.rgb.empty() != e.mask.empty()) {
    throw std::invalid_argument("episode rgb, depth and mask must all be present or all empty");
  }
  s.rgb = e.rgb;  // shallow: shares the pixels
  s.depth = e.depth;
  s.mask = e.mask;

  s.strategy = static_cast<int32_t>(e.strategy);
  for (const TrajectoryStep& step : e.trajectory) {
    s.primitive.push_back(step.primitive);
    AppendPose(step.placement.X_BP, &s.trajectory_pose);
    s.trajectory_extension.push_back(step.placement.extension);
  }
  s.critical_step = e.critical_step;
  s.production_cost = e.production_cost;
  for (const Affordance& a : e.affordances) {
    s.affordances.push_back({static_cast<int8_t>(a.strategy), a.y, a.z, a.roll, a.extension,
                             a.extension_min, a.extension_max, a.cost, a.mode});
  }
  if (e.perception) {
    const EpisodePerception& p = *e.perception;
    s.has_perception = true;
    s.recon_nodes_per_face = p.walls[0].vertices.size();
    for (const TriangleMesh& wall : p.walls) {
      if (wall.vertices.size() != s.recon_nodes_per_face) {
        throw std::invalid_argument("episode perception walls have different node counts");
      }
      for (const Eigen::Vector3d& v : wall.vertices) s.recon_wall_nodes.insert(s.recon_wall_nodes.end(), {v.x(), v.y(), v.z()});
    }
    if (p.object_ids.size() != p.objects.size()) throw std::invalid_argument("perception object ids and meshes differ");
    for (size_t k = 0; k < p.objects.size(); ++k) {
      const TriangleMesh& m = p.objects[k];
      for (const Eigen::Vector3d& v : m.vertices) s.recon_vertices.insert(s.recon_vertices.end(), {v.x(), v.y(), v.z()});
      for (const Eigen::Vector3i& t : m.triangles) s.recon_triangles.insert(s.recon_triangles.end(), {t[0], t[1], t[2]});
      s.recon_vertex_count.push_back(static_cast<int32_t>(m.vertices.size()));
      s.recon_triangle_count.push_back(static_cast<int32_t>(m.triangles.size()));
      s.recon_object_id.push_back(p.object_ids[k]);
    }
    for (const auto* grid : {&p.occupy, &p.object, &p.blade}) {
      if (grid->size() != static_cast<size_t>(kVoxelCount)) throw std::invalid_argument("voxel channels must hold 32^3 values");
    }
    s.voxel_occupy = p.occupy;
    s.voxel_object = p.object;
    s.voxel_blade = p.blade;
  }
  if (e.replay) {
    s.has_replay = true;
    s.replay = *e.replay;
  }
  return s;
}

/// XXH3-128 over a little-endian byte stream; strings and arrays carry their
/// length first, so the stream parses back uniquely.
class Hasher {
 public:
  Hasher() : state_(XXH3_createState()) {
    if (!state_ || XXH3_128bits_reset(state_) != XXH_OK) throw std::bad_alloc();
  }
  ~Hasher() { XXH3_freeState(state_); }
  Hasher(const Hasher&) = delete;
  Hasher& operator=(const Hasher&) = delete;

  void Bytes(const void* data, size_t size) {
    if (size > 0) XXH3_128bits_update(state_, data, size);
  }
  template <typename T>
  void Value(T v) {
    static_assert(std::is_arithmetic_v<T>);
    Bytes(&v, sizeof(v));
  }
  void String(const std::string& s) {
    Value<uint64_t>(s.size());
    Bytes(s.data(), s.size());
  }
  void Strings(const std::vector<std::string>& v) {
    Value<uint64_t>(v.size());
    for (const std::string& s : v) String(s);
  }
  void Doubles(const double* v, size_t n) {
    Value<uint64_t>(n);
    Bytes(v, n * sizeof(double));
  }
  void Doubles(const std::vector<double>& v) { Doubles(v.data(), v.size()); }
  /// rows, cols, channels (int32 each), then the pixels row by row.
  void Image(const cv::Mat& image, int channels) {
    Value<int32_t>(image.rows);
    Value<int32_t>(image.cols);
    Value<int32_t>(channels);
    for (int r = 0; r < image.rows; ++r) Bytes(image.ptr(r), image.cols * image.elemSize());
  }
  std::string Hex() const {
    XXH128_canonical_t canonical;
    XXH128_canonicalFromHash(&canonical, XXH3_128bits_digest(state_));
    static constexpr char kDigits[] = "0123456789abcdef";
    std::string hex;
    for (unsigned char byte : canonical.digest) {
      hex += kDigits[byte >> 4];
      hex += kDigits[byte & 15];
    }
    return hex;
  }

 private:
  XXH3_state_t* state_;
};

/// The canonical stream of docs/dataset.md ("Content hash").
std::string Hash(const StoredEpisode& s) {
  Hasher h;
  h.String(kHashDomain);
  h.Value(s.index);
  h.Value(s.seed);
  h.String(s.scene_json);
  h.Doubles(s.K.data(), s.K.size());
  h.Doubles(s.X_BC.data(), s.X_BC.size());
  h.Doubles(s.item_pose);
  h.Doubles(s.item_scale);
  h.Strings(s.item_mesh);
  h.Strings(s.item_family);
  h.Doubles(s.wall_nodes);
  h.Value(s.gcu);
  h.Value(s.rejections);
  h.Image(s.rgb, 3);
  h.Image(s.depth, 1);
  h.Image(s.mask, 1);
  h.Value(s.strategy);
  h.Strings(s.primitive);
  h.Doubles(s.trajectory_pose);
  h.Doubles(s.trajectory_extension);
  h.Value(s.critical_step);
  h.Value(s.production_cost);
  h.Value<uint64_t>(s.affordances.size());
  for (const AffordanceRow& a : s.affordances) {
    h.Value<int32_t>(a.strategy);
    for (double v : {a.y, a.z, a.roll, a.extension, a.extension_min, a.extension_max, a.cost})
      h.Value(v);
    h.Value(a.mode);
  }
  // Perception: hashed only when present, so episodes without it keep their hash.
  if (s.has_perception) {
    h.String("perception");
    h.Doubles(s.recon_wall_nodes);
    h.Doubles(s.recon_vertices);
    for (const auto* v : {&s.recon_triangles, &s.recon_vertex_count, &s.recon_triangle_count, &s.recon_object_id}) {
      h.Value<uint64_t>(v->size());
      h.Bytes(v->data(), v->size() * sizeof(int32_t));
    }
    for (const auto* v : {&s.voxel_occupy, &s.voxel_object, &s.voxel_blade}) {
      h.Value<uint64_t>(v->size());
      h.Bytes(v->data(), v->size());
    }
  }
  // Replay: hashed only when present, in the field order of docs/dataset.md.
  if (s.has_replay) {
    const validator::ReplayResult& r = s.replay;
    h.String("replay");
    h.Value<int32_t>(static_cast<int32_t>(r.verdict));
    h.String(r.detail);
    h.Value<int32_t>(r.failed_step);
    h.Value<int32_t>(r.steps);
    h.Value<uint8_t>(r.reached_extension ? 1 : 0);
    for (double v : {r.failure_time, r.commanded_extension, r.achieved_extension, r.max_blade_force,
                     r.max_item_displacement, r.max_item_tilt})
      h.Value(v);
    h.Doubles(r.max_wall_deflection.data(), r.max_wall_deflection.size());
    h.Value<uint8_t>(r.back_push_through ? 1 : 0);
    h.Value<uint8_t>(r.lateral_push_through ? 1 : 0);
    h.Value<int32_t>(r.items_ejected);
    h.Value<int32_t>(r.items_toppled);
    h.Value<uint64_t>(r.items.size());
    for (const validator::ItemReplay& item : r.items) {
      h.Value(item.max_blade_force);
      h.Value(item.displacement);
      h.Value(item.tilt);
      h.Value<uint8_t>(item.ejected ? 1 : 0);
      h.Value<uint8_t>(item.toppled ? 1 : 0);
    }
  }
  return h.Hex();
}

cv::Mat Continuous(const cv::Mat& m) { return m.isContinuous() ? m : m.clone(); }

std::vector<hsize_t> ImageDims(const cv::Mat& image, int channels) {
  std::vector<hsize_t> dims{static_cast<hsize_t>(image.rows), static_cast<hsize_t>(image.cols)};
  if (channels > 1) dims.push_back(channels);
  return dims;
}

void WriteEpisode(const Node& episodes, const StoredEpisode& s, const std::string& hash) {
  const Node g = episodes.CreateGroup(EpisodeName(s.index));
  g.WriteScalar("index", s.index);
  g.WriteScalar("seed", s.seed);

  // Observation. RGB order on disk (h5py / matplotlib convention).
  cv::Mat rgb;
  if (!s.rgb.empty()) cv::cvtColor(s.rgb, rgb, cv::COLOR_BGR2RGB);
  g.WriteArray("rgb", ImageDims(s.rgb, 3), rgb.ptr<uint8_t>(), kImageStorage);
  g.OpenObject("rgb").SetAttribute("channel_order", "RGB");
  const cv::Mat depth = Continuous(s.depth);
  g.WriteArray("depth", ImageDims(s.depth, 1), depth.ptr<float>(), kImageStorage);
  const cv::Mat mask = Continuous(s.mask);
  g.WriteArray("mask", ImageDims(s.mask, 1), mask.ptr<uint8_t>(), kImageStorage);

  // Scene.
  g.WriteArray("K", {3, 3}, s.K.data());
  g.WriteArray("X_BC", {7}, s.X_BC.data());
  g.WriteString("scene_json", s.scene_json);
  const Node items = g.CreateGroup("items");
  const hsize_t n_items = s.item_mesh.size();
  items.WriteArray("pose", {n_items, 7}, s.item_pose.data());
  items.WriteArray("scale", {n_items, 3}, s.item_scale.data());
  items.WriteStrings("mesh", s.item_mesh);
  items.WriteStrings("family", s.item_family);
  const Node walls = g.CreateGroup("walls");
  walls.WriteArray("nodes", {sim::kNumWallFaces, s.wall_nodes_per_face, 3}, s.wall_nodes.data());
  walls.OpenObject("nodes").SetAttribute("face_order", "left,right,top,bottom,back");
  g.WriteScalar("gcu", s.gcu);
  g.WriteScalar("rejections", s.rejections);

  // Production label.
  g.WriteScalar("strategy", s.strategy);
  g.OpenObject("strategy")
      .SetAttribute("name", validator::StrategyName(static_cast<Strategy>(s.strategy)));
  const Node trajectory = g.CreateGroup("trajectory");
  const hsize_t steps = s.primitive.size();
  trajectory.WriteStrings("primitive", s.primitive);
  trajectory.WriteArray("pose", {steps, 7}, s.trajectory_pose.data());
  trajectory.WriteArray("extension", {steps}, s.trajectory_extension.data());
  g.WriteScalar("critical_step", s.critical_step);
  g.WriteScalar("production_cost", s.production_cost);

  // Ground-truth affordance set.
  g.WriteCompound("affordances", AffordanceType(), s.affordances.size(), s.affordances.data(),
                  kTableStorage);

  // Perception from the observation alone (optional).
  if (s.has_perception) {
    const Node p = g.CreateGroup("perception");
    const Node recon_walls = p.CreateGroup("walls");
    recon_walls.WriteArray("nodes", {sim::kNumWallFaces, s.recon_nodes_per_face, 3}, s.recon_wall_nodes.data());
    const Node objects = p.CreateGroup("objects");
    objects.WriteArray("vertices", {s.recon_vertices.size() / 3, 3}, s.recon_vertices.data(), kTableStorage);
    objects.WriteArray("triangles", {s.recon_triangles.size() / 3, 3}, s.recon_triangles.data(), kTableStorage);
    objects.WriteArray("vertex_count", {s.recon_vertex_count.size()}, s.recon_vertex_count.data());
    objects.WriteArray("triangle_count", {s.recon_triangle_count.size()}, s.recon_triangle_count.data());
    objects.WriteArray("id", {s.recon_object_id.size()}, s.recon_object_id.data());
    const Node voxels = p.CreateGroup("voxels");
    const std::vector<hsize_t> grid = {kVoxels, kVoxels, kVoxels};
    voxels.WriteArray("occupy", grid, s.voxel_occupy.data(), kImageStorage);
    voxels.WriteArray("object", grid, s.voxel_object.data(), kImageStorage);
    voxels.WriteArray("blade", grid, s.voxel_blade.data(), kImageStorage);
  }

  // Physics replay of the production trajectory (optional).
  if (s.has_replay) {
    const validator::ReplayResult& r = s.replay;
    const Node p = g.CreateGroup("replay");
    p.WriteScalar("verdict", static_cast<int32_t>(r.verdict));
    p.OpenObject("verdict").SetAttribute("name", validator::VerdictName(r.verdict));
    p.WriteString("detail", r.detail);
    p.WriteScalar("failed_step", static_cast<int32_t>(r.failed_step));
    p.WriteScalar("steps", static_cast<int32_t>(r.steps));
    p.WriteScalar("reached_extension", static_cast<uint8_t>(r.reached_extension ? 1 : 0));
    p.WriteScalar("failure_time", r.failure_time);
    p.WriteScalar("commanded_extension", r.commanded_extension);
    p.WriteScalar("achieved_extension", r.achieved_extension);
    p.WriteScalar("max_blade_force", r.max_blade_force);
    p.WriteScalar("max_item_displacement", r.max_item_displacement);
    p.WriteScalar("max_item_tilt", r.max_item_tilt);
    p.WriteArray("max_wall_deflection", {sim::kNumWallFaces}, r.max_wall_deflection.data());
    p.WriteScalar("back_push_through", static_cast<uint8_t>(r.back_push_through ? 1 : 0));
    p.WriteScalar("lateral_push_through", static_cast<uint8_t>(r.lateral_push_through ? 1 : 0));
    p.WriteScalar("items_ejected", static_cast<int32_t>(r.items_ejected));
    p.WriteScalar("items_toppled", static_cast<int32_t>(r.items_toppled));
    std::vector<double> force, displacement, tilt;
    std::vector<uint8_t> ejected, toppled;
    for (const validator::ItemReplay& item : r.items) {
      force.push_back(item.max_blade_force);
      displacement.push_back(item.displacement);
      tilt.push_back(item.tilt);
      ejected.push_back(item.ejected ? 1 : 0);
      toppled.push_back(item.toppled ? 1 : 0);
    }
    const Node replay_items = p.CreateGroup("items");
    const hsize_t n = r.items.size();
    replay_items.WriteArray("max_blade_force", {n}, force.data());
    replay_items.WriteArray("displacement", {n}, displacement.data());
    replay_items.WriteArray("tilt", {n}, tilt.data());
    replay_items.WriteArray("ejected", {n}, ejected.data());
    replay_items.WriteArray("toppled", {n}, toppled.data());
  }

  g.SetAttribute("content_hash", hash);
}

/// Throws InputError unless `dims` matches `expected` (-1 = any extent).
void ExpectShape(const std::string& file, const Node& g, const std::string& name,
                 const std::vector<hsize_t>& dims, const std::vector<int64_t>& expected,
                 const std::string& rule) {
  bool ok = dims.size() == expected.size();
  for (size_t i = 0; ok && i < dims.size(); ++i)
    ok = expected[i] < 0 || dims[i] == static_cast<hsize_t>(expected[i]);
  if (ok) return;
  std::string shape = "shape [";
  for (size_t i = 0; i < dims.size(); ++i) shape += (i ? ", " : "") + std::to_string(dims[i]);
  ThrowInputError(file, g.Child(name), shape + "]", rule);
}

void ExpectStrategy(const std::string& file, const std::string& field, int value) {
  if (value < 0 || value >= validator::kNumStrategies) {
    ThrowInputError(file, field, std::to_string(value),
                    "must be 0 (Direct), 1 (Corner) or 2 (Wall)");
  }
}

cv::Mat ImageFrom(const std::vector<unsigned char>& bytes, const std::vector<hsize_t>& dims,
                  int type) {
  if (dims[0] == 0 || dims[1] == 0) return cv::Mat();
  const cv::Mat view(static_cast<int>(dims[0]), static_cast<int>(dims[1]), type,
                     const_cast<unsigned char*>(bytes.data()));
  return view.clone();
}

/// Reads everything stored for one episode (images back in BGR order).
StoredEpisode ReadStored(const std::string& file, const Node& g) {
  StoredEpisode s;
  s.index = g.ReadScalar<uint64_t>("index");
  s.seed = g.ReadScalar<uint64_t>("seed");

  std::vector<hsize_t> dims;
  std::vector<unsigned char> bytes;
  dims = g.ReadArray("rgb", internal::Scalar::kUint8, &bytes);
  ExpectShape(file, g, "rgb", dims, {-1, -1, 3}, "must be H x W x 3");
  const hsize_t height = dims[0], width = dims[1];
  const cv::Mat rgb = ImageFrom(bytes, dims, CV_8UC3);
  if (!rgb.empty()) cv::cvtColor(rgb, s.rgb, cv::COLOR_RGB2BGR);
  const int64_t h = static_cast<int64_t>(height), w = static_cast<int64_t>(width);
  dims = g.ReadArray("depth", internal::Scalar::kFloat32, &bytes);
  ExpectShape(file, g, "depth", dims, {h, w}, "must be H x W like rgb");
  s.depth = ImageFrom(bytes, dims, CV_32FC1);
  dims = g.ReadArray("mask", internal::Scalar::kUint8, &bytes);
  ExpectShape(file, g, "mask", dims, {h, w}, "must be H x W like rgb");
  s.mask = ImageFrom(bytes, dims, CV_8UC1);

  const std::vector<double> K = g.ReadArray<double>("K", &dims);
  ExpectShape(file, g, "K", dims, {3, 3}, "must be 3 x 3");
  std::copy(K.begin(), K.end(), s.K.begin());
  const std::vector<double> X_BC = g.ReadArray<double>("X_BC", &dims);
  ExpectShape(file, g, "X_BC", dims, {7}, "must be [x, y, z, qw, qx, qy, qz]");
  std::copy(X_BC.begin(), X_BC.end(), s.X_BC.begin());
  s.scene_json = g.ReadString("scene_json");
  const Node items = g.OpenGroup("items");
  s.item_pose = items.ReadArray<double>("pose", &dims);
  ExpectShape(file, items, "pose", dims, {-1, 7}, "must be N x 7");
  const int64_t n_items = static_cast<int64_t>(dims[0]);
  s.item_scale = items.ReadArray<double>("scale", &dims);
  ExpectShape(file, items, "scale", dims, {n_items, 3}, "must be N x 3 like items/pose");
  s.item_mesh = items.ReadStrings("mesh");
  ExpectShape(file, items, "mesh", {s.item_mesh.size()}, {n_items}, "must hold N like items/pose");
  s.item_family = items.ReadStrings("family");
  ExpectShape(file, items, "family", {s.item_family.size()}, {n_items},
              "must hold N like items/pose");
  const Node walls = g.OpenGroup("walls");
  s.wall_nodes = walls.ReadArray<double>("nodes", &dims);
  ExpectShape(file, walls, "nodes", dims, {sim::kNumWallFaces, -1, 3}, "must be 5 x n^2 x 3");
  s.wall_nodes_per_face = dims[1];
  s.gcu = g.ReadScalar<double>("gcu");
  s.rejections = g.ReadScalar<int32_t>("rejections");

  s.strategy = g.ReadScalar<int32_t>("strategy");
  ExpectStrategy(file, g.Child("strategy"), s.strategy);
  const Node trajectory = g.OpenGroup("trajectory");
  s.primitive = trajectory.ReadStrings("primitive");
  const int64_t steps = static_cast<int64_t>(s.primitive.size());
  s.trajectory_pose = trajectory.ReadArray<double>("pose", &dims);
  ExpectShape(file, trajectory, "pose", dims, {steps, 7}, "must be T x 7 like primitive");
  s.trajectory_extension = trajectory.ReadArray<double>("extension", &dims);
  ExpectShape(file, trajectory, "extension", dims, {steps}, "must hold T like primitive");
  s.critical_step = g.ReadScalar<int32_t>("critical_step");
  s.production_cost = g.ReadScalar<double>("production_cost");

  const internal::CompoundType type = AffordanceType();
  size_t rows = 0;
  const std::vector<unsigned char> table =
      g.ReadCompound("affordances", type.memory(), sizeof(AffordanceRow), &rows);
  s.affordances.resize(rows);
  if (rows > 0) std::memcpy(s.affordances.data(), table.data(), rows * sizeof(AffordanceRow));
  for (size_t i = 0; i < rows; ++i) {
    ExpectStrategy(file, g.Child("affordances") + "[" + std::to_string(i) + "].strategy",
                   s.affordances[i].strategy);
  }
  if (g.Has("perception")) {
    s.has_perception = true;
    const Node p = g.OpenGroup("perception");
    const Node recon_walls = p.OpenGroup("walls");
    s.recon_wall_nodes = recon_walls.ReadArray<double>("nodes", &dims);
    ExpectShape(file, recon_walls, "nodes", dims, {sim::kNumWallFaces, -1, 3}, "must be 5 x n^2 x 3");
    s.recon_nodes_per_face = dims[1];
    const Node objects = p.OpenGroup("objects");
    s.recon_vertices = objects.ReadArray<double>("vertices", &dims);
    ExpectShape(file, objects, "vertices", dims, {-1, 3}, "must be V x 3");
    const int64_t vertices = static_cast<int64_t>(dims[0]);
    s.recon_triangles = objects.ReadArray<int32_t>("triangles", &dims);
    ExpectShape(file, objects, "triangles", dims, {-1, 3}, "must be F x 3");
    const int64_t triangles = static_cast<int64_t>(dims[0]);
    s.recon_vertex_count = objects.ReadArray<int32_t>("vertex_count", &dims);
    const int64_t n_objects = static_cast<int64_t>(dims[0]);
    s.recon_triangle_count = objects.ReadArray<int32_t>("triangle_count", &dims);
    ExpectShape(file, objects, "triangle_count", dims, {n_objects}, "must hold one count per object");
    s.recon_object_id = objects.ReadArray<int32_t>("id", &dims);
    ExpectShape(file, objects, "id", dims, {n_objects}, "must hold one id per object");
    int64_t v_sum = 0, t_sum = 0;
    for (int64_t k = 0; k < n_objects; ++k) {
      v_sum += s.recon_vertex_count[k];
      t_sum += s.recon_triangle_count[k];
    }
    if (v_sum != vertices || t_sum != triangles) {
      ThrowInputError(file, objects.Child("vertex_count"), std::to_string(v_sum),
                      "per-object counts must add up to the vertex and triangle tables");
    }
    const Node voxels = p.OpenGroup("voxels");
    for (auto [name, out] : {std::pair{"occupy", &s.voxel_occupy}, {"object", &s.voxel_object}, {"blade", &s.voxel_blade}}) {
      *out = voxels.ReadArray<uint8_t>(name, &dims);
      ExpectShape(file, voxels, name, dims, {kVoxels, kVoxels, kVoxels}, "must be 32 x 32 x 32");
    }
  }
  if (g.Has("replay")) {
    s.has_replay = true;
    validator::ReplayResult& r = s.replay;
    const Node p = g.OpenGroup("replay");
    const int32_t verdict = p.ReadScalar<int32_t>("verdict");
    if (verdict < 0 || verdict >= validator::kNumReplayVerdicts) {
      ThrowInputError(file, p.Child("verdict"), std::to_string(verdict),
                      "must be 0 .. " + std::to_string(validator::kNumReplayVerdicts - 1));
    }
    r.verdict = static_cast<validator::ReplayVerdict>(verdict);
    r.detail = p.ReadString("detail");
    r.failed_step = p.ReadScalar<int32_t>("failed_step");
    r.steps = p.ReadScalar<int32_t>("steps");
    r.reached_extension = p.ReadScalar<uint8_t>("reached_extension") != 0;
    r.failure_time = p.ReadScalar<double>("failure_time");
    r.commanded_extension = p.ReadScalar<double>("commanded_extension");
    r.achieved_extension = p.ReadScalar<double>("achieved_extension");
    r.max_blade_force = p.ReadScalar<double>("max_blade_force");
    r.max_item_displacement = p.ReadScalar<double>("max_item_displacement");
    r.max_item_tilt = p.ReadScalar<double>("max_item_tilt");
    const std::vector<double> deflection = p.ReadArray<double>("max_wall_deflection", &dims);
    ExpectShape(file, p, "max_wall_deflection", dims, {sim::kNumWallFaces}, "must hold 5 faces");
    std::copy(deflection.begin(), deflection.end(), r.max_wall_deflection.begin());
    r.back_push_through = p.ReadScalar<uint8_t>("back_push_through") != 0;
    r.lateral_push_through = p.ReadScalar<uint8_t>("lateral_push_through") != 0;
    r.items_ejected = p.ReadScalar<int32_t>("items_ejected");
    r.items_toppled = p.ReadScalar<int32_t>("items_toppled");
    const Node replay_items = p.OpenGroup("items");
    const std::vector<double> force = replay_items.ReadArray<double>("max_blade_force", &dims);
    const int64_t n = static_cast<int64_t>(dims.empty() ? 0 : dims[0]);
    ExpectShape(file, replay_items, "max_blade_force", dims, {n_items}, "must hold N like items/pose");
    const std::vector<double> displacement = replay_items.ReadArray<double>("displacement", &dims);
    ExpectShape(file, replay_items, "displacement", dims, {n}, "must hold N like items/pose");
    const std::vector<double> tilt = replay_items.ReadArray<double>("tilt", &dims);
    ExpectShape(file, replay_items, "tilt", dims, {n}, "must hold N like items/pose");
    const std::vector<uint8_t> ejected = replay_items.ReadArray<uint8_t>("ejected", &dims);
    ExpectShape(file, replay_items, "ejected", dims, {n}, "must hold N like items/pose");
    const std::vector<uint8_t> toppled = replay_items.ReadArray<uint8_t>("toppled", &dims);
    ExpectShape(file, replay_items, "toppled", dims, {n}, "must hold N like items/pose");
    for (int64_t i = 0; i < n; ++i) {
      r.items.push_back({force[i], displacement[i], tilt[i], ejected[i] != 0, toppled[i] != 0});
    }
  }
  return s;
}

Episode Rebuild(const std::string& file, const std::string& group, StoredEpisode s,
                std::string hash) {
  Episode e;
  e.index = s.index;
  e.seed = s.seed;
  const std::string json_name = group + "/scene_json";
  json scene;
  try {
    scene = json::parse(s.scene_json);
  } catch (const json::parse_error& error) {
    ThrowInputError(file, json_name, "invalid JSON", error.what());
  }
  e.scene = sim::SceneFromJson(scene, file + ": " + json_name);
  e.rgb = std::move(s.rgb);
  e.depth = std::move(s.depth);
  e.mask = std::move(s.mask);
  e.strategy = static_cast<Strategy>(s.strategy);
  for (size_t t = 0; t < s.primitive.size(); ++t) {
    std::array<double, 7> pose;
    std::copy_n(s.trajectory_pose.begin() + 7 * t, 7, pose.begin());
    e.trajectory.push_back({s.primitive[t], {PoseFromArray(pose), s.trajectory_extension[t]}});
  }
  e.critical_step = s.critical_step;
  e.production_cost = s.production_cost;
  for (const AffordanceRow& a : s.affordances) {
    e.affordances.push_back({static_cast<Strategy>(a.strategy), a.y, a.z, a.roll, a.extension,
                             a.extension_min, a.extension_max, a.cost, a.mode});
  }
  if (s.has_perception) {
    EpisodePerception p;
    const size_t n = s.recon_nodes_per_face;
    for (int f = 0; f < sim::kNumWallFaces; ++f) {
      p.walls[f] = e.scene.pod.NominalWall(static_cast<sim::WallFace>(f), static_cast<int>(std::lround(std::sqrt(n))));
      if (p.walls[f].vertices.size() != n) {
        ThrowInputError(file, group + "/perception/walls/nodes", std::to_string(n), "must be a square number of nodes");
      }
      for (size_t k = 0; k < n; ++k) {
        const double* v = &s.recon_wall_nodes[3 * (f * n + k)];
        p.walls[f].vertices[k] = Eigen::Vector3d(v[0], v[1], v[2]);
      }
    }
    size_t v0 = 0, t0 = 0;
    for (size_t k = 0; k < s.recon_object_id.size(); ++k) {
      TriangleMesh m;
      for (int32_t i = 0; i < s.recon_vertex_count[k]; ++i, ++v0) {
        m.vertices.emplace_back(s.recon_vertices[3 * v0], s.recon_vertices[3 * v0 + 1], s.recon_vertices[3 * v0 + 2]);
      }
      for (int32_t i = 0; i < s.recon_triangle_count[k]; ++i, ++t0) {
        const Eigen::Vector3i t(s.recon_triangles[3 * t0], s.recon_triangles[3 * t0 + 1], s.recon_triangles[3 * t0 + 2]);
        if (t.minCoeff() < 0 || t.maxCoeff() >= s.recon_vertex_count[k]) {
          ThrowInputError(file, group + "/perception/objects/triangles", std::to_string(t0), "index out of range");
        }
        m.triangles.push_back(t);
      }
      p.objects.push_back(std::move(m));
      p.object_ids.push_back(s.recon_object_id[k]);
    }
    p.occupy = std::move(s.voxel_occupy);
    p.object = std::move(s.voxel_object);
    p.blade = std::move(s.voxel_blade);
    e.perception = std::move(p);
  }
  if (s.has_replay) e.replay = std::move(s.replay);
  e.content_hash = std::move(hash);
  return e;
}

/// Runs `body` and turns adapter failures into the standard InputError.
template <typename F>
auto Guarded(const std::string& file, F&& body) {
  try {
    return body();
  } catch (const Hdf5Error& e) {
    ThrowInputError(file, e.object(), e.what(),
                    e.object() == "file"
                        ? "must be a complete stowsim HDF5 shard"
                        : "must be present and readable in a complete stowsim shard");
  }
}

/// Opens a shard and checks its identity and version; fills `info` if given.
/// Returns the file and the names of its episode groups, in index order.
Node OpenShard(const std::string& file, ShardInfo* info, std::vector<std::string>* groups) {
  Node root = Node::OpenFile(file);
  if (!root.HasAttribute("format")) {
    ThrowInputError(
        file, "format", "(missing)",
        "not a stowsim shard: the root attribute must be \"" + std::string(kFormat) + "\"");
  }
  const std::string format = root.StringAttribute("format");
  if (format != kFormat) {
    ThrowInputError(file, "format", "\"" + format + "\"",
                    "not a stowsim shard: must be \"" + std::string(kFormat) + "\"");
  }
  if (!root.HasAttribute("stowsim_schema_version")) {
    ThrowInputError(file, "stowsim_schema_version", "(missing)",
                    "this stowsim reads version " + std::to_string(kDatasetSchemaVersion));
  }
  const int64_t version = root.Attribute<int64_t>("stowsim_schema_version");
  if (version != kDatasetSchemaVersion) {
    ThrowInputError(file, "stowsim_schema_version", std::to_string(version),
                    "this stowsim reads version " + std::to_string(kDatasetSchemaVersion));
  }
  ShardInfo read;
  read.family = root.StringAttribute("family");
  read.config_yaml = root.StringAttribute("config_yaml");
  read.base_seed = root.Attribute<uint64_t>("base_seed");
  read.shard_index = static_cast<int>(root.Attribute<int32_t>("shard_index"));
  read.shard_count = static_cast<int>(root.Attribute<int32_t>("shard_count"));
  read.first_episode = root.Attribute<uint64_t>("first_episode");
  read.episodes_total = root.Attribute<uint64_t>("episodes_total");
  read.stowsim_version = root.StringAttribute("stowsim_version");
  const uint64_t count = root.Attribute<uint64_t>("episode_count");

  const Node episodes = root.OpenGroup("episodes");
  *groups = episodes.Children();
  static const std::regex kEpisodeName("[0-9]{8}");
  for (const std::string& name : *groups) {
    if (!std::regex_match(name, kEpisodeName)) {
      ThrowInputError(file, episodes.Child(name), "(unexpected object)",
                      "episode groups are named by their 8-digit index");
    }
  }
  if (groups->size() != count) {
    ThrowInputError(file, "episode_count", std::to_string(count),
                    "but the file holds " + std::to_string(groups->size()) + " episodes");
  }
  if (info) *info = read;
  return root;
}

}  // namespace

std::string ShardFileName(int index, int count) {
  if (count < 1 || count > kMaxShardCount || index < 0 || index >= count) {
    throw std::invalid_argument("ShardFileName: need 0 <= index < count <= 99999, got index " +
                                std::to_string(index) + " of " + std::to_string(count));
  }
  char name[64];
  std::snprintf(name, sizeof(name), "shard-%05d-of-%05d.h5", index, count);
  return name;
}

std::string ContentHash(const Episode& episode) { return Hash(Store(episode)); }

void WriteShard(const std::string& path, const ShardInfo& info,
                const std::vector<Episode>& episodes) {
  if (info.shard_count < 1 || info.shard_index < 0 || info.shard_index >= info.shard_count) {
    throw std::invalid_argument("WriteShard " + path + ": shard_index " +
                                std::to_string(info.shard_index) + " of " +
                                std::to_string(info.shard_count) + " is out of range");
  }
  std::vector<StoredEpisode> stored;
  stored.reserve(episodes.size());
  for (size_t i = 0; i < episodes.size(); ++i) {
    const Episode& e = episodes[i];
    if (e.index > kMaxEpisodeIndex || (i > 0 && e.index <= episodes[i - 1].index)) {
      throw std::invalid_argument("WriteShard " + path + ": episode indices must increase and be " +
                                  "<= 99999999; episode " + std::to_string(i) + " has index " +
                                  std::to_string(e.index));
    }
    stored.push_back(Store(e));
    const std::string hash = Hash(stored.back());
    if (e.content_hash != hash) {
      throw std::invalid_argument("WriteShard " + path + ": episode " + std::to_string(e.index) +
                                  " has content_hash \"" + e.content_hash +
                                  "\", must be ContentHash(episode) = " + hash);
    }
  }
  WriteAtomically(path, [&](const std::string& tmp) {
    Hdf5Session session;
    try {
      const Node root = Node::CreateFile(tmp);
      root.SetAttribute("stowsim_schema_version", static_cast<int32_t>(kDatasetSchemaVersion));
      root.SetAttribute("format", kFormat);
      root.SetAttribute("family", info.family);
      root.SetAttribute("config_yaml", info.config_yaml);
      root.SetAttribute("base_seed", info.base_seed);
      root.SetAttribute("shard_index", static_cast<int32_t>(info.shard_index));
      root.SetAttribute("shard_count", static_cast<int32_t>(info.shard_count));
      root.SetAttribute("first_episode", info.first_episode);
      root.SetAttribute("episodes_total", info.episodes_total);
      root.SetAttribute("stowsim_version", info.stowsim_version);
      root.SetAttribute("episode_count", static_cast<uint64_t>(episodes.size()));
      const Node group = root.CreateGroup("episodes");
      for (size_t i = 0; i < stored.size(); ++i)
        WriteEpisode(group, stored[i], episodes[i].content_hash);
    } catch (const Hdf5Error& e) {
      throw std::runtime_error("cannot write " + tmp + ": " + e.object() + " " + e.what());
    }
  });
}

std::vector<Episode> ReadShard(const std::string& path, ShardInfo* info) {
  Hdf5Session session;
  return Guarded(path, [&] {
    std::vector<std::string> groups;
    const Node root = OpenShard(path, info, &groups);
    const Node episodes = root.OpenGroup("episodes");
    std::vector<Episode> out;
    out.reserve(groups.size());
    for (const std::string& name : groups) {
      const Node g = episodes.OpenGroup(name);
      StoredEpisode s = ReadStored(path, g);
      if (EpisodeName(s.index) != name) {
        ThrowInputError(path, g.Child("index"), std::to_string(s.index),
                        "must equal the group name " + name);
      }
      const std::string stored_hash = g.StringAttribute("content_hash");
      const std::string hash = Hash(s);
      if (hash != stored_hash) {
        ThrowInputError(path, g.Child("content_hash"), stored_hash,
                        "does not match the episode's content (recomputed " + hash +
                            "): the episode was modified or damaged");
      }
      out.push_back(Rebuild(path, g.path(), std::move(s), stored_hash));
    }
    return out;
  });
}

std::vector<EpisodeSummary> ReadShardSummary(const std::string& path, ShardInfo* info) {
  Hdf5Session session;
  return Guarded(path, [&] {
    std::vector<std::string> groups;
    const Node root = OpenShard(path, info, &groups);
    const Node episodes = root.OpenGroup("episodes");
    const internal::CompoundType type = AffordanceType();
    const internal::Hid mode_only = type.MemberOnly("mode");
    std::vector<EpisodeSummary> out;
    for (const std::string& name : groups) {
      const Node g = episodes.OpenGroup(name);
      EpisodeSummary s;
      s.index = g.ReadScalar<uint64_t>("index");
      s.seed = g.ReadScalar<uint64_t>("seed");
      const int32_t strategy = g.ReadScalar<int32_t>("strategy");
      ExpectStrategy(path, g.Child("strategy"), strategy);
      s.strategy = static_cast<Strategy>(strategy);
      s.gcu = g.ReadScalar<double>("gcu");
      s.production_cost = g.ReadScalar<double>("production_cost");
      const std::vector<hsize_t> item_dims = g.OpenGroup("items").Dims("pose");
      ExpectShape(path, g, "items/pose", item_dims, {-1, 7}, "must be N x 7");
      s.items = static_cast<int>(item_dims[0]);
      size_t rows = 0;
      const std::vector<unsigned char> modes =
          g.ReadCompound("affordances", mode_only.get(), sizeof(int32_t), &rows);
      std::set<int32_t> labels;
      for (size_t i = 0; i < rows; ++i) {
        int32_t mode;
        std::memcpy(&mode, modes.data() + i * sizeof(int32_t), sizeof(mode));
        if (mode >= 0) labels.insert(mode);
      }
      s.affordances = static_cast<int>(rows);
      s.modes = static_cast<int>(labels.size());
      s.rejections = g.ReadScalar<int32_t>("rejections");
      s.content_hash = g.StringAttribute("content_hash");
      out.push_back(std::move(s));
    }
    return out;
  });
}

std::vector<std::string> ListShards(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (!fs::is_directory(dir, error)) {
    ThrowInputError(dir, "directory", fs::exists(dir, error) ? "not a directory" : "(missing)",
                    "must be an existing directory of shards");
  }
  static const std::regex kShardName("shard-([0-9]{5})-of-([0-9]{5})\\.h5");
  std::vector<std::tuple<int, int, std::string>> found;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    std::smatch match;
    if (!std::regex_match(name, match, kShardName) || !entry.is_regular_file(error)) continue;
    found.emplace_back(std::stoi(match[1]), std::stoi(match[2]), entry.path().string());
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> paths;
  for (const auto& [index, count, file] : found) paths.push_back(file);
  return paths;
}

}  // namespace stowsim::generator

namespace stowsim::generator {

std::vector<EpisodeVoxels> ReadShardVoxels(const std::string& path, ShardInfo* info) {
  Hdf5Session session;
  return Guarded(path, [&] {
    std::vector<std::string> groups;
    const Node root = OpenShard(path, info, &groups);
    const Node episodes = root.OpenGroup("episodes");
    std::vector<EpisodeVoxels> out;
    out.reserve(groups.size());
    for (const std::string& name : groups) {
      const Node g = episodes.OpenGroup(name);
      EpisodeVoxels v;
      v.index = g.ReadScalar<uint64_t>("index");
      v.content_hash = g.StringAttribute("content_hash");
      if (!g.Has("perception")) {
        ThrowInputError(path, g.Child("perception"), "(missing)",
                        "training needs the perception voxels of every episode");
      }
      const Node voxels = g.OpenGroup("perception").OpenGroup("voxels");
      std::vector<hsize_t> dims;
      for (auto [field, grid] : {std::pair{"occupy", &v.occupy}, {"object", &v.object}, {"blade", &v.blade}}) {
        *grid = voxels.ReadArray<uint8_t>(field, &dims);
        ExpectShape(path, voxels, field, dims, {kVoxels, kVoxels, kVoxels}, "must be 32 x 32 x 32");
      }
      out.push_back(std::move(v));
    }
    return out;
  });
}

}  // namespace stowsim::generator
