// Item meshes in and out (io/mesh/mesh_io.h): an OBJ reads with its duplicate
// vertices joined, a PLY export reads back as the same triangles, and files
// assimp should not see (another format, an oversized file) are refused before
// it reads them.
#include "io/mesh/mesh_io.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/errors.h"

namespace stowsim::io {
namespace {

namespace fs = std::filesystem;

std::string Scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "stowsim_mesh_io_test";
  fs::create_directories(dir);
  return (dir / name).string();
}

std::string Refusal(const std::string& path) {
  try {
    LoadMesh(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(read)";
}

TEST(MeshIoTest, AnObjBoxReadsAsEightCornersAndTwelveTriangles) {
  const TriangleMesh box = LoadMesh(std::string(STOWSIM_SOURCE_ROOT) + "/assets/items/box.obj");
  EXPECT_EQ(box.vertices.size(), 8u);
  EXPECT_EQ(box.triangles.size(), 12u);
}

TEST(MeshIoTest, APlyExportReadsBackAsTheSameTriangles) {
  const TriangleMesh box = LoadMesh(std::string(STOWSIM_SOURCE_ROOT) + "/assets/items/box.obj");
  const std::string ply = Scratch("box.ply");
  ExportPly(ply, {{&box, {0.2f, 0.4f, 0.6f}}});
  const TriangleMesh back = LoadMesh(ply);
  ASSERT_EQ(back.triangles.size(), box.triangles.size());
  ASSERT_EQ(back.vertices.size(), box.vertices.size());
  for (size_t i = 0; i < box.vertices.size(); ++i) {
    EXPECT_LT((back.vertices[i] - box.vertices[i]).norm(), 1e-6) << "vertex " << i;
  }
}

TEST(MeshIoTest, AnotherFormatIsRefusedBeforeAssimpReadsIt) {
  // The OFF file the mesh fuzz target found: assimp 5.2.5's OFF importer and
  // triangulation abort the process on it (ai_assert numOut != mNumFaces).
  const std::string off = Scratch("four_faces_claimed.off");
  std::ofstream(off) << "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 3\n3 0 3 2\n3 1 2 3\n";
  EXPECT_EQ(Refusal(off),
            off + ": mesh = \".off\", must be an OBJ, STL or PLY file (.obj, .stl, .ply)");
  const std::string none = Scratch("no_extension");
  std::ofstream(none) << "v 0 0 0\n";
  EXPECT_EQ(Refusal(none),
            none + ": mesh = (no extension), must be an OBJ, STL or PLY file (.obj, .stl, .ply)");
}

TEST(MeshIoTest, AFileOver64MiBIsRefusedBeforeAssimpReadsIt) {
  const std::string big = Scratch("huge.STL");
  fs::remove(big);
  { std::ofstream(big) << "solid x\n"; }
  fs::resize_file(big, (uintmax_t{64} << 20) + (uintmax_t{1} << 20));  // sparse: no disk used
  EXPECT_EQ(Refusal(big), big + ": mesh = 65 MiB, an item mesh must be at most 64 MiB");
  fs::remove(big);
}

}  // namespace
}  // namespace stowsim::io
