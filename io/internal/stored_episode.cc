#include "io/internal/stored_episode.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/enum_names.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/voxel_grid.h"
#include "io/scene_io.h"

namespace stowsim::io::internal {
namespace {

using nlohmann::json;

void AppendPose(const Eigen::Isometry3d& X, std::vector<double>* out) {
  const std::array<double, 7> a = PoseToArray(X);
  out->insert(out->end(), a.begin(), a.end());
}

void AppendPoint(const Eigen::Vector3d& v, std::vector<double>* out) {
  out->insert(out->end(), {v.x(), v.y(), v.z()});
}

/// The wall grids as 5 x n^2 x 3; throws `ragged` when the faces differ in node count.
std::vector<double> WallNodes(const std::array<TriangleMesh, kNumWallFaces>& walls,
                              const char* ragged) {
  std::vector<double> nodes;
  for (const TriangleMesh& wall : walls) {
    if (wall.vertices.size() != walls[0].vertices.size()) throw std::invalid_argument(ragged);
    for (const Eigen::Vector3d& v : wall.vertices) AppendPoint(v, &nodes);
  }
  return nodes;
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

StoredPerception StorePerception(const EpisodePerception& p) {
  StoredPerception s;
  s.wall_nodes = WallNodes(p.walls, "episode perception walls have different node counts");
  if (p.object_ids.size() != p.objects.size()) {
    throw std::invalid_argument("perception object ids and meshes differ");
  }
  for (size_t k = 0; k < p.objects.size(); ++k) {
    const TriangleMesh& m = p.objects[k];
    for (const Eigen::Vector3d& v : m.vertices) AppendPoint(v, &s.vertices);
    for (const Eigen::Vector3i& t : m.triangles)
      s.triangles.insert(s.triangles.end(), {t[0], t[1], t[2]});
    s.vertex_count.push_back(static_cast<int32_t>(m.vertices.size()));
    s.triangle_count.push_back(static_cast<int32_t>(m.triangles.size()));
    s.object_id.push_back(p.object_ids[k]);
  }
  for (const auto* grid : {&p.occupy, &p.object, &p.blade}) {
    if (grid->size() != static_cast<size_t>(kVoxelCount)) {
      throw std::invalid_argument("voxel channels must hold 32^3 values");
    }
  }
  s.occupy = p.occupy;
  s.object = p.object;
  s.blade = p.blade;
  return s;
}

EpisodePerception RebuildPerception(const std::string& file, const std::string& group,
                                    const sim::Scene& scene, StoredPerception s) {
  EpisodePerception p;
  const size_t n = s.wall_nodes.size() / (3 * kNumWallFaces);
  for (int f = 0; f < kNumWallFaces; ++f) {
    p.walls[f] = scene.pod.NominalWall(static_cast<WallFace>(f),
                                       static_cast<int>(std::lround(std::sqrt(n))));
    if (p.walls[f].vertices.size() != n) {
      ThrowInputError(file, group + "/perception/walls/nodes", std::to_string(n),
                      "must be a square number of nodes");
    }
    for (size_t k = 0; k < n; ++k) {
      const double* v = &s.wall_nodes[3 * (f * n + k)];
      p.walls[f].vertices[k] = Eigen::Vector3d(v[0], v[1], v[2]);
    }
  }
  size_t v0 = 0, t0 = 0;
  for (size_t k = 0; k < s.object_id.size(); ++k) {
    TriangleMesh m;
    for (int32_t i = 0; i < s.vertex_count[k]; ++i, ++v0) {
      m.vertices.emplace_back(s.vertices[3 * v0], s.vertices[3 * v0 + 1], s.vertices[3 * v0 + 2]);
    }
    for (int32_t i = 0; i < s.triangle_count[k]; ++i, ++t0) {
      const Eigen::Vector3i t(s.triangles[3 * t0], s.triangles[3 * t0 + 1],
                              s.triangles[3 * t0 + 2]);
      if (t.minCoeff() < 0 || t.maxCoeff() >= s.vertex_count[k]) {
        ThrowInputError(file, group + "/perception/objects/triangles", std::to_string(t0),
                        "index out of range");
      }
      m.triangles.push_back(t);
    }
    p.objects.push_back(std::move(m));
    p.object_ids.push_back(s.object_id[k]);
  }
  p.occupy = std::move(s.occupy);
  p.object = std::move(s.object);
  p.blade = std::move(s.blade);
  return p;
}

}  // namespace

BladePlacement StoredPlacement(const StoredEpisode& s, size_t t) {
  assert(7 * (t + 1) <= s.trajectory_pose.size() && t < s.trajectory_extension.size());
  std::array<double, 7> pose;
  std::copy_n(s.trajectory_pose.begin() + 7 * t, 7, pose.begin());
  return {PoseFromArray(pose), s.trajectory_extension[t]};
}

StoredEpisode Store(const Episode& e) {
  StoredEpisode s;
  s.index = e.index;
  s.seed = e.seed;
  const json scene = io::SceneToJson(e.scene);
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
  s.wall_nodes = WallNodes(e.scene.walls, "episode walls have different node counts");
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
    s.primitive.push_back(Name(step.primitive));
    AppendPose(step.placement.X_BP, &s.trajectory_pose);
    s.trajectory_extension.push_back(step.placement.extension);
  }
  s.critical_step = e.critical_step;
  s.production_cost = e.production_cost;
  for (const Affordance& a : e.affordances) {
    s.affordances.push_back({static_cast<int8_t>(a.strategy), a.y, a.z, a.roll, a.extension,
                             a.extension_min, a.extension_max, a.cost, a.mode});
  }
  if (e.perception) s.perception = StorePerception(*e.perception);
  s.replay = e.replay;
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
  e.scene = io::SceneFromJson(scene, file + ": " + json_name);
  e.rgb = std::move(s.rgb);
  e.depth = std::move(s.depth);
  e.mask = std::move(s.mask);
  e.strategy = static_cast<Strategy>(s.strategy);
  for (size_t t = 0; t < s.primitive.size(); ++t) {
    const auto primitive = Parse<validator::Primitive>(
        s.primitive[t], file, group + "/trajectory/primitive[" + std::to_string(t) + "]");
    e.trajectory.push_back({primitive, StoredPlacement(s, t)});
  }
  e.critical_step = s.critical_step;
  e.production_cost = s.production_cost;
  for (const AffordanceRow& a : s.affordances) {
    e.affordances.push_back({static_cast<Strategy>(a.strategy), a.y, a.z, a.roll, a.extension,
                             a.extension_min, a.extension_max, a.cost, a.mode});
  }
  if (s.perception) {
    e.perception = RebuildPerception(file, group, e.scene, std::move(*s.perception));
  }
  e.replay = std::move(s.replay);
  e.content_hash = std::move(hash);
  return e;
}

}  // namespace stowsim::io::internal
