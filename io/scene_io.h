#pragma once
/// @file A scene on disk: scene.json (everything needed to rebuild it), the
/// rendered view (rgb.png, depth.png, mask.png) and scene.ply for mesh viewers.
///
/// The field-by-field layout is documented in docs/scene_output.md.

#include <string>

#include <nlohmann/json.hpp>

#include "sim/depth_noise.h"
#include "sim/renderer.h"
#include "sim/scene.h"

namespace stowsim::io {

constexpr int kSceneJsonVersion = 1;

/// The scene as JSON: camera K and X_BC, pod, settled wall nodes, items (mesh,
/// scale, pose, mass, friction, colour), light, GCU, seed and generation stats.
nlohmann::json SceneToJson(const sim::Scene& scene);
/// Rebuilds a scene from SceneToJson output (item meshes are reloaded from
/// their paths). Throws InputError naming `file` and the field on bad input.
sim::Scene SceneFromJson(const nlohmann::json& j, const std::string& file);
/// Reads scene.json. Throws InputError on unreadable or malformed files.
sim::Scene LoadSceneJson(const std::string& path);

/// Depth in metres (CV_32F) to the on-disk 16-bit format: 0.1 mm units, 0 = no
/// return, values beyond 6.5535 m clamp to 0 (no return).
cv::Mat DepthToMillimetreTenths(const cv::Mat& depth_m);
cv::Mat DepthFromMillimetreTenths(const cv::Mat& depth_u16);

/// Writes rgb.png, depth.png, mask.png, scene.ply and, last, scene.json into
/// `dir` (created if missing), each file atomically.
/// An 8-bit colour view of metric depth for people: the TURBO colour map from
/// the nearest (blue) to the farthest (red) return of the image, no return black.
cv::Mat DepthPreview(const cv::Mat& depth);

void WriteSceneDirectory(const sim::Scene& scene, const sim::RenderOutput& view,
                         const std::string& dir);

}  // namespace stowsim::io
