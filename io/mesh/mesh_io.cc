#include "io/mesh/mesh_io.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>

#include "core/atomic_file.h"
#include "core/errors.h"

namespace stowsim::io {

namespace {

/// An item mesh this large is no item (10^6 triangles of binary STL are 50 MB).
constexpr uintmax_t kMaxMeshFileBytes = uintmax_t{64} << 20;

/// The first `n` bytes of `path` ("" when it cannot be read).
std::string FileHead(const std::string& path, size_t n) {
  std::ifstream in(path, std::ios::binary);
  std::string head(n, '\0');
  in.read(head.data(), static_cast<std::streamsize>(n));
  head.resize(static_cast<size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  return head;
}

/// Refuses a binary STL or a PLY whose header claims more facets or elements
/// than its `bytes` can hold, before assimp reserves memory for them: a binary
/// STL of n facets holds 84 + 50 n bytes; every PLY element takes at least one
/// byte (binary) or two (ASCII: a value and a separator).
void CheckClaimedCounts(const std::string& path, const std::string& extension, uintmax_t bytes) {
  if (extension == ".stl") {
    const std::string head = FileHead(path, 84);
    if (head.size() < 84 || head.rfind("solid", 0) == 0) return;  // ASCII, or assimp refuses it
    const uint32_t facets = static_cast<uint32_t>(static_cast<unsigned char>(head[80])) |
                            static_cast<uint32_t>(static_cast<unsigned char>(head[81])) << 8 |
                            static_cast<uint32_t>(static_cast<unsigned char>(head[82])) << 16 |
                            static_cast<uint32_t>(static_cast<unsigned char>(head[83])) << 24;
    if (84 + 50 * uintmax_t{facets} > bytes) {
      ThrowInputError(path, "facet count", std::to_string(facets),
                      "a binary STL of that many facets holds " +
                          std::to_string(84 + 50 * uintmax_t{facets}) + " bytes, the file " +
                          std::to_string(bytes));
    }
    return;
  }
  if (extension != ".ply") return;
  std::istringstream header(FileHead(path, 64 << 10));
  uintmax_t per_element = 2, claimed = 0;
  for (std::string line; std::getline(header, line) && line.rfind("end_header", 0) != 0;) {
    std::istringstream words(line);
    std::string keyword, name, format;
    words >> keyword;
    if (keyword == "format" && words >> format) per_element = format == "ascii" ? 2 : 1;
    uintmax_t count = 0;
    if (keyword != "element" || !(words >> name >> count)) continue;
    if (count > bytes || claimed + count * per_element > bytes) {
      ThrowInputError(path, "element " + name, std::to_string(count),
                      "more elements than the file's " + std::to_string(bytes) + " bytes can hold");
    }
    claimed += count * per_element;
  }
}

/// Refuses, before assimp reads a byte, a file of another format than OBJ, STL
/// or PLY (assimp 5.2's other importers abort the process on some damaged
/// files: its OFF importer fails an ai_assert, docs/reliability.md), a file
/// over kMaxMeshFileBytes and one whose header claims more than it holds
/// (CheckClaimedCounts).
void CheckMeshFile(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (extension != ".obj" && extension != ".stl" && extension != ".ply") {
    ThrowInputError(path, "mesh", extension.empty() ? "(no extension)" : "\"" + extension + "\"",
                    "must be an OBJ, STL or PLY file (.obj, .stl, .ply)");
  }
  std::error_code error;
  const uintmax_t bytes = std::filesystem::file_size(path, error);
  if (!error && bytes > kMaxMeshFileBytes) {
    ThrowInputError(path, "mesh", std::to_string(bytes >> 20) + " MiB",
                    "an item mesh must be at most 64 MiB");
  }
  if (!error) CheckClaimedCounts(path, extension, bytes);
}

}  // namespace

TriangleMesh LoadMesh(const std::string& path) {
  CheckMeshFile(path);
  Assimp::Importer importer;
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                  aiProcess_PreTransformVertices | aiProcess_SortByPType);
  if (scene == nullptr) {
    ThrowInputError(path, "mesh", "unreadable",
                    std::string("assimp: ") + importer.GetErrorString());
  }
  TriangleMesh mesh;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    const int offset = static_cast<int>(mesh.vertices.size());
    for (unsigned i = 0; i < am->mNumVertices; ++i) {
      const aiVector3D& v = am->mVertices[i];
      if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) {
        ThrowInputError(path, "vertex " + std::to_string(i), "non-finite",
                        "coordinates must be finite");
      }
      mesh.vertices.emplace_back(v.x, v.y, v.z);
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines carry no surface
      mesh.triangles.emplace_back(offset + static_cast<int>(face.mIndices[0]),
                                  offset + static_cast<int>(face.mIndices[1]),
                                  offset + static_cast<int>(face.mIndices[2]));
    }
  }
  if (mesh.triangles.empty()) {
    ThrowInputError(path, "triangles", "0", "a mesh must contain at least one triangle");
  }
  return mesh;
}

void ExportPly(const std::string& path, const std::vector<ColoredMesh>& elements) {
  // Build a minimal aiScene: one material, one mesh per element, all under the root node.
  auto scene = std::make_unique<aiScene>();
  scene->mRootNode = new aiNode();
  scene->mNumMaterials = 1;
  scene->mMaterials = new aiMaterial*[1];
  scene->mMaterials[0] = new aiMaterial();
  scene->mNumMeshes = static_cast<unsigned>(elements.size());
  scene->mMeshes = new aiMesh*[elements.size()];
  scene->mRootNode->mNumMeshes = scene->mNumMeshes;
  scene->mRootNode->mMeshes = new unsigned[elements.size()];
  for (size_t e = 0; e < elements.size(); ++e) {
    const TriangleMesh& src = *elements[e].mesh;
    auto* am = new aiMesh();
    scene->mMeshes[e] = am;
    scene->mRootNode->mMeshes[e] = static_cast<unsigned>(e);
    am->mMaterialIndex = 0;
    am->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
    am->mNumVertices = static_cast<unsigned>(src.vertices.size());
    am->mVertices = new aiVector3D[am->mNumVertices];
    am->mColors[0] = new aiColor4D[am->mNumVertices];
    const Eigen::Vector3f& c = elements[e].color;
    for (size_t i = 0; i < src.vertices.size(); ++i) {
      const Eigen::Vector3d& v = src.vertices[i];
      am->mVertices[i] = aiVector3D(static_cast<ai_real>(v.x()), static_cast<ai_real>(v.y()),
                                    static_cast<ai_real>(v.z()));
      am->mColors[0][i] = aiColor4D(c.x(), c.y(), c.z(), 1.0f);
    }
    am->mNumFaces = static_cast<unsigned>(src.triangles.size());
    am->mFaces = new aiFace[am->mNumFaces];
    for (size_t f = 0; f < src.triangles.size(); ++f) {
      aiFace& face = am->mFaces[f];
      face.mNumIndices = 3;
      face.mIndices = new unsigned[3];
      for (int k = 0; k < 3; ++k) face.mIndices[k] = static_cast<unsigned>(src.triangles[f][k]);
    }
  }
  // Exported to memory and written by us, with the write checked: a full disk
  // is then reported naming the file and the cause, as for every other file.
  Assimp::Exporter exporter;
  const aiExportDataBlob* blob = exporter.ExportToBlob(scene.get(), "ply");
  if (blob == nullptr) {
    throw std::runtime_error("cannot export " + path + ": " + exporter.GetErrorString());
  }
  WriteBytesAtomically(path, static_cast<const char*>(blob->data), blob->size);
}

}  // namespace stowsim::io
