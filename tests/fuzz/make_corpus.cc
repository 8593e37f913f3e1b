// Writes the seed corpus of every fuzz target (tests/fuzz/corpus/<target>/,
// docs/reliability.md): small valid files of each format, made with stowsim's
// own writers, so that the fuzzers start from inputs every reader accepts.
//
//   build/tests/fuzz/fuzz_make_corpus tests/fuzz/corpus
//
// The shard seeds are one generated default-family episode made small (images
// an eighth of the size with K scaled to match, 12 of its valid lines, one
// reconstructed object), once whole and once without perception and replay. Each seed is
// read back by its reader before it is kept: a seed that is refused fails the
// program. Deterministic: the same stowsim writes the same files.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include <torch/torch.h>
#include <opencv2/imgproc.hpp>

#include "core/blade.h"
#include "core/voxel_grid.h"
#include "generator/generate.h"
#include "io/dataset.h"
#include "io/mesh/mesh_io.h"
#include "io/predictions.h"
#include "io/rgbd_view.h"
#include "model/checkpoint.h"
#include "tests/fuzz/checkpoint_tiny_net.h"

namespace stowsim::fuzz {
namespace {

namespace fs = std::filesystem;

std::string Root(const std::string& relative) {
  return std::string(STOWSIM_SOURCE_ROOT) + "/" + relative;
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void Spit(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
  if (!out) throw std::runtime_error("cannot write " + path);
}

/// A copy of `from` as `to`, with `prefix` before its bytes (the mesh target's
/// extension byte).
void CopySeed(const std::string& from, const std::string& to, const std::string& prefix = "") {
  Spit(to, prefix + Slurp(from));
}

/// One generated episode, made small, and its shard's attributes.
io::Episode SmallEpisode(const std::string& scratch, io::ShardInfo* info) {
  generator::GenerateOptions o;
  o.config_path = Root("scenes/default.yaml");
  o.episodes = 1;
  o.seed = 5;
  o.threads = 1;
  o.out_dir = scratch + "/data";
  generator::RunGenerate(o);
  io::Episode e = io::ReadShard(io::ListShards(o.out_dir).at(0), info).at(0);
  for (cv::Mat* m : {&e.rgb, &e.depth, &e.mask}) {
    cv::Mat small;
    cv::resize(*m, small, cv::Size(m->cols / 8, m->rows / 8), 0, 0, cv::INTER_NEAREST);
    *m = small;
  }
  CameraIntrinsics& k = e.scene.intrinsics;
  k.width = e.rgb.cols;
  k.height = e.rgb.rows;
  k.fx /= 8;
  k.fy /= 8;
  k.cx = (k.cx + 0.5) / 8 - 0.5;
  k.cy = (k.cy + 0.5) / 8 - 0.5;
  if (e.affordances.size() > 12) e.affordances.resize(12);
  if (e.perception && e.perception->objects.size() > 1) {
    e.perception->objects.resize(1);
    e.perception->object_ids.resize(1);
  }
  e.content_hash = io::ContentHash(e);
  return e;
}

void ShardSeeds(const std::string& scratch, const std::string& out) {
  io::ShardInfo info;
  const io::Episode full = SmallEpisode(scratch, &info);
  io::Episode bare = full;
  bare.perception.reset();
  bare.replay.reset();
  bare.content_hash = io::ContentHash(bare);
  info.episodes_total = 1;
  const std::string whole = out + "/small_episode.h5", plain = out + "/bare_episode.h5";
  io::WriteShard(whole, info, {full});
  io::WriteShard(plain, info, {bare});
  for (const std::string& path : {whole, plain}) {
    io::ReadShard(path);
    io::ReadShardInputs(path, {true, false});
  }
  io::ReadShardVoxels(whole);
}

void PredictionSeeds(const std::string& out) {
  io::PredictionFile file;
  file.method = "fuzz";
  file.k = 2;
  file.candidates = 3;
  file.dataset = "default";
  for (uint64_t i = 0; i < 2; ++i) {
    io::EpisodePrediction p;
    p.episode = i;
    for (int j = 0; j < 2; ++j) {
      p.top_k.push_back({StraightPlacement(0.0, 0.01 * j, 0.05, 0.1, 0.12), 1.0 - 0.1 * j});
    }
    p.candidates = p.top_k;
    file.episodes.push_back(p);
  }
  io::WritePredictions(out + "/two_episodes.h5", file);
  for (io::EpisodePrediction& p : file.episodes) {
    p.blade_occupancy.assign(kVoxelCount, 0);
    p.blade_occupancy[100] = 1;
  }
  file.inference_ms = 2.5;
  io::WritePredictions(out + "/with_occupancy.h5", file);
  for (const char* name : {"/two_episodes.h5", "/with_occupancy.h5"})
    io::ReadPredictions(out + name);
}

void CheckpointSeeds(const std::string& out) {
  torch::manual_seed(3);
  TinyNet net;
  model::CheckpointMeta meta;
  meta.epochs_done = 2;
  model::SaveCheckpoint(out + "/tiny.vvckpt", *net, kTinyNet, nullptr, meta);
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(1e-3));
  model::SaveCheckpoint(out + "/tiny_with_optimizer.vvckpt", *net, kTinyNet, &adam, meta);
  for (const char* name : {"/tiny.vvckpt", "/tiny_with_optimizer.vvckpt"}) {
    model::LoadCheckpoint(out + name, *net, kTinyNet);
  }
}

void MeshSeeds(const std::string& scratch, const std::string& out) {
  // Byte 0 picks the importer (mesh_fuzz.cc): 0 OBJ, 1 STL, 2 PLY.
  for (const char* item : {"box", "book", "hex_prism"}) {
    CopySeed(Root("assets/items/") + item + ".obj", out + "/" + item + ".obj",
             std::string(1, '\0'));
  }
  Spit(out + "/tetrahedron.stl",
       "\x01solid t\n"
       " facet normal 0 0 -1\n  outer loop\n   vertex 0 0 0\n   vertex 0 1 0\n   vertex 1 0 0\n"
       "  endloop\n endfacet\n"
       " facet normal 0 -1 0\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 0 1\n"
       "  endloop\n endfacet\n"
       "endsolid t\n");
  const TriangleMesh box = io::LoadMesh(Root("assets/items/box.obj"));
  io::ExportPly(scratch + "/box.ply", {{&box, {0.5f, 0.5f, 0.5f}}});
  CopySeed(scratch + "/box.ply", out + "/box.ply", "\x02");
}

void ViewSeeds(const std::string& out_npy, const std::string& out_camera) {
  cv::Mat depth(3, 4, CV_32FC1, cv::Scalar(0.5f));
  depth.at<float>(1, 2) = 0.0f;
  io::WriteDepthNpy(out_npy + "/depth_4x3.npy", depth);
  io::ReadDepthNpy(out_npy + "/depth_4x3.npy");
  CameraIntrinsics k;
  k.width = 4;
  k.height = 3;
  k.fx = k.fy = 3.25;
  k.cx = 1.5;
  k.cy = 1.0;
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  X_BC.translation() = Eigen::Vector3d(-0.34, 0.01, 0.21);
  const std::string dir = out_camera + "/.view";
  fs::create_directories(dir);
  io::WriteRgbdCamera(dir, k, X_BC, PodGeometry{});
  fs::rename(dir + "/camera.yaml", out_camera + "/camera.yaml");
  fs::remove_all(dir);
}

void MakeCorpus(const std::string& corpus) {
  const std::string scratch = (fs::temp_directory_path() / "stowsim_make_corpus").string();
  fs::remove_all(scratch);
  fs::create_directories(scratch);
  auto target = [&](const std::string& name) {
    const std::string dir = corpus + "/" + name;
    fs::create_directories(dir);
    return dir;
  };
  ShardSeeds(scratch, target("shard"));
  PredictionSeeds(target("predictions"));
  CheckpointSeeds(target("checkpoint"));
  for (const char* family : {"default", "high_clutter", "deformed"}) {
    CopySeed(Root("scenes/") + family + ".yaml", target("scene_config") + "/" + family + ".yaml");
  }
  CopySeed(Root("config/replay.yaml"), target("replay_config") + "/replay.yaml");
  CopySeed(Root("config/paper_production.yaml"),
           target("paper_production") + "/paper_production.yaml");
  for (const char* urdf : {"blade", "pod"}) {
    CopySeed(Root("assets/") + urdf + ".urdf", target("urdf") + "/" + urdf + ".urdf");
  }
  MeshSeeds(scratch, target("mesh"));
  ViewSeeds(target("depth_npy"), target("rgbd_camera"));
  fs::remove_all(scratch);
}

}  // namespace
}  // namespace stowsim::fuzz

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_corpus CORPUS_DIR (tests/fuzz/corpus)\n");
    return 2;
  }
  try {
    stowsim::fuzz::MakeCorpus(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_make_corpus: %s\n", e.what());
    return 1;
  }
  std::printf("fuzz_make_corpus: wrote the seeds under %s\n", argv[1]);
  return 0;
}
