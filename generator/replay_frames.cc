#include "generator/replay_frames.h"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "io/image_file.h"
#include "sim/renderer.h"

namespace stowsim::generator {

namespace fs = std::filesystem;

void RenderReplayFrames(const io::Episode& ep, const BladeSpec& blade,
                        const std::vector<validator::ReplayFrame>& frames, const std::string& dir) {
  fs::create_directories(dir);
  const CameraIntrinsics& K = ep.scene.intrinsics;
  sim::Renderer renderer(K.width, K.height);
  cv::VideoWriter video((fs::path(dir) / "replay.avi").string(),
                        cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30.0,
                        cv::Size(K.width, K.height));
  if (!video.isOpened()) throw std::runtime_error("cannot open " + dir + "/replay.avi for MJPG");
  sim::Scene scene = ep.scene;
  for (size_t k = 0; k < frames.size(); ++k) {
    for (size_t i = 0; i < scene.items.size(); ++i) scene.items[i].X_BI = frames[k].X_BI[i];
    std::vector<TriangleMesh> storage;
    std::vector<sim::RenderMesh> meshes = sim::SceneRenderMeshes(scene, &storage);
    const TriangleMesh plate = PlateMesh(blade, frames[k].blade);
    meshes.push_back({&plate, Eigen::Vector3f(0.85f, 0.1f, 0.1f), 250});
    const sim::RenderOutput view = renderer.Render(meshes, K, scene.X_BC, scene.light);
    char name[64];
    std::snprintf(name, sizeof name, "frame_%05zu.png", k);
    io::WriteImageAtomically((fs::path(dir) / name).string(), view.rgb);
    video.write(view.rgb);
  }
}

}  // namespace stowsim::generator
