#include "sim/renderer.h"

#include <cmath>
#include <cstring>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/geometry.h"
#include "tests/sim/testing/ray_cast.h"

// The reference for depth and mask is Bullet's ray caster (an independent
// implementation of ray/triangle intersection), shooting one ray through each
// pixel centre (u, v) given by CameraIntrinsics::Ray. Rasterisation samples the
// same pixel centres, so the two should agree everywhere except on pixels whose
// centre lies within rounding distance of a triangle edge.

namespace stowsim::sim {
namespace {

using ::testing::HasSubstr;
using testing::RayCast;
using testing::Reference;

// ---------------------------------------------------------------------------
// Scene construction.

// Two triangles a-b-c, a-c-d (counter-clockwise as listed).
TriangleMesh Quad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                  const Eigen::Vector3d& d) {
  TriangleMesh mesh;
  mesh.vertices = {a, b, c, d};
  mesh.triangles = {Eigen::Vector3i(0, 1, 2), Eigen::Vector3i(0, 2, 3)};
  return mesh;
}

// A closed box of the given size centred at X_BO, each face split into an
// n x n grid of quads (so that the scene has a realistic triangle count).
TriangleMesh Box(const Eigen::Vector3d& size, const Eigen::Isometry3d& X_BO, int n) {
  TriangleMesh box;
  for (int axis = 0; axis < 3; ++axis) {
    for (const double sign : {-1.0, 1.0}) {
      // Face normal along sign * e_axis; (s, t) span the face with s x t = normal.
      const Eigen::Vector3d normal = sign * Eigen::Vector3d::Unit(axis);
      const Eigen::Vector3d s = Eigen::Vector3d::Unit((axis + 1) % 3);
      const Eigen::Vector3d t = normal.cross(s);
      TriangleMesh face;
      for (int i = 0; i <= n; ++i) {
        for (int j = 0; j <= n; ++j) {
          const double a = -0.5 + static_cast<double>(i) / n;
          const double b = -0.5 + static_cast<double>(j) / n;
          face.vertices.push_back((0.5 * normal + a * s + b * t).cwiseProduct(size));
        }
      }
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          const int v00 = i * (n + 1) + j, v10 = v00 + n + 1, v01 = v00 + 1, v11 = v10 + 1;
          face.triangles.emplace_back(v00, v10, v11);
          face.triangles.emplace_back(v00, v11, v01);
        }
      }
      box.Append(face);
    }
  }
  return box.Transformed(X_BO);
}

Eigen::Isometry3d Pose(const Eigen::Vector3d& p, double yaw = 0.0, double pitch = 0.0) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()))
                   .toRotationMatrix();
  X.translation() = p;
  return X;
}

// An open-fronted bin (x in [0, 0.4] into the bin, y in [-0.25, 0.25], z in
// [0, 0.3]; the face x = 0 is open toward the camera) holding three boxes and
// a tilted box. Element ids: bin 1, boxes 2..5. About 4,800 triangles.
struct Scene {
  std::vector<TriangleMesh> meshes;
  std::vector<RenderMesh> elements;
};

Scene BinScene() {
  const double d = 0.4, w = 0.25, h = 0.3;
  TriangleMesh bin;
  bin.Append(Quad({0, -w, 0}, {d, -w, 0}, {d, w, 0}, {0, w, 0}));    // bottom
  bin.Append(Quad({0, -w, h}, {0, w, h}, {d, w, h}, {d, -w, h}));    // top
  bin.Append(Quad({d, -w, 0}, {d, -w, h}, {d, w, h}, {d, w, 0}));    // back
  bin.Append(Quad({0, w, 0}, {d, w, 0}, {d, w, h}, {0, w, h}));      // left
  bin.Append(Quad({0, -w, 0}, {0, -w, h}, {d, -w, h}, {d, -w, 0}));  // right
  constexpr int kGrid = 10;
  Scene scene;
  scene.meshes = {
      bin,
      Box({0.12, 0.10, 0.08}, Pose({0.25, 0.10, 0.04}, 0.3), kGrid),
      Box({0.08, 0.08, 0.15}, Pose({0.30, -0.12, 0.075}), kGrid),
      Box({0.10, 0.15, 0.05}, Pose({0.12, -0.02, 0.025}, -0.2), kGrid),
      Box({0.10, 0.06, 0.06}, Pose({0.20, 0.03, 0.13}, 0.35, 0.5), kGrid),  // tilted
  };
  const Eigen::Vector3f colors[] = {{0.55f, 0.55f, 0.6f},
                                    {0.8f, 0.3f, 0.2f},
                                    {0.2f, 0.7f, 0.3f},
                                    {0.25f, 0.35f, 0.85f},
                                    {0.9f, 0.8f, 0.2f}};
  for (size_t i = 0; i < scene.meshes.size(); ++i) {
    scene.elements.push_back(RenderMesh{&scene.meshes[i], colors[i], static_cast<uint8_t>(i + 1)});
  }
  return scene;
}

CameraIntrinsics RealisticIntrinsics() {
  CameraIntrinsics k;
  k.width = 640;
  k.height = 480;
  k.fx = 524.3;
  k.fy = 525.7;
  k.cx = 321.2;  // deliberately off the image centre
  k.cy = 237.9;
  return k;
}

Eigen::Isometry3d BinCamera() {
  return LookAt({-0.45, 0.0, 0.2}, {0.15, 0.0, 0.12}, Eigen::Vector3d::UnitZ());
}

// ---------------------------------------------------------------------------
// Failure output (STYLE.md §8).

void WriteImages(const std::string& name, const RenderOutput& out, const Reference* ref) {
  const std::string dir = ::testing::TempDir();
  const auto depth_mm = [](const cv::Mat& depth) {
    cv::Mat mm;
    depth.convertTo(mm, CV_16UC1, 1000.0);
    return mm;
  };
  const auto mask_visible = [](const cv::Mat& mask) { return cv::Mat(mask * 40); };
  cv::imwrite(dir + name + "_rgb.png", out.rgb);
  cv::imwrite(dir + name + "_depth_mm.png", depth_mm(out.depth));
  cv::imwrite(dir + name + "_mask_x40.png", mask_visible(out.mask));
  if (ref != nullptr) {
    cv::imwrite(dir + name + "_ref_depth_mm.png", depth_mm(ref->depth));
    cv::imwrite(dir + name + "_ref_mask_x40.png", mask_visible(ref->mask));
  }
  std::cerr << "renderer_test: wrote " << dir << name << "_*.png\n";
}

// The bin scene rendered once and ray-cast once, shared by the tests below.
struct BinSceneResult {
  Scene scene;
  RenderOutput out;
  Reference ref;
};

const BinSceneResult& RenderedBinScene() {
  static const BinSceneResult* result = [] {
    auto r = new BinSceneResult{BinScene(), {}, {}};
    const CameraIntrinsics k = RealisticIntrinsics();
    Renderer renderer(k.width, k.height);
    r->out = renderer.Render(r->scene.elements, k, BinCamera(), Light{});
    r->ref = RayCast(r->scene.elements, k, BinCamera(), 3.0);
    return r;
  }();
  return *result;
}

bool SameBytes(const cv::Mat& a, const cv::Mat& b) {
  return a.type() == b.type() && a.size() == b.size() && a.isContinuous() && b.isContinuous() &&
         std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

// ---------------------------------------------------------------------------

TEST(RendererTest, OutputsHaveIntrinsicsSizeAndTypes) {
  const BinSceneResult& r = RenderedBinScene();
  const CameraIntrinsics k = RealisticIntrinsics();
  EXPECT_EQ(r.out.rgb.type(), CV_8UC3);
  EXPECT_EQ(r.out.depth.type(), CV_32FC1);
  EXPECT_EQ(r.out.mask.type(), CV_8UC1);
  for (const cv::Mat* m : {&r.out.rgb, &r.out.depth, &r.out.mask}) {
    EXPECT_EQ(m->cols, k.width);
    EXPECT_EQ(m->rows, k.height);
  }
}

TEST(RendererTest, DepthMatchesBulletRayCast) {
  const BinSceneResult& r = RenderedBinScene();
  // A pixel agrees when both see nothing, or both see a surface within 1 mm.
  // Only pixels whose centre sits on a silhouette edge may differ (rasteriser
  // tie rules vs Bullet's edge tolerance), far fewer than 1 % of the image.
  constexpr double kToleranceM = 1e-3;
  constexpr double kMinAgreement = 0.99;
  int agree = 0, hits = 0;
  const int total = r.out.depth.rows * r.out.depth.cols;
  for (int v = 0; v < r.out.depth.rows; ++v) {
    for (int u = 0; u < r.out.depth.cols; ++u) {
      const float z = r.out.depth.at<float>(v, u);
      const float z_ref = r.ref.depth.at<float>(v, u);
      if (z_ref > 0) ++hits;
      if ((z == 0) == (z_ref == 0) && std::abs(z - z_ref) <= kToleranceM) ++agree;
    }
  }
  // The scene must fill most of the view, with some background around the bin.
  EXPECT_GT(hits, total / 2);
  EXPECT_LT(hits, total);
  EXPECT_GE(static_cast<double>(agree) / total, kMinAgreement)
      << agree << " of " << total << " pixels agree";
  if (HasFailure()) WriteImages("renderer_depth", r.out, &r.ref);
}

TEST(RendererTest, MaskMatchesBulletRayCastHitId) {
  const BinSceneResult& r = RenderedBinScene();
  // Same edge argument as for depth: ≥ 99 % of pixels must carry the same id.
  constexpr double kMinAgreement = 0.99;
  const int total = r.out.mask.rows * r.out.mask.cols;
  const int agree = total - cv::countNonZero(r.out.mask != r.ref.mask);
  EXPECT_GE(static_cast<double>(agree) / total, kMinAgreement)
      << agree << " of " << total << " pixels agree";
  // Every element is visible somewhere.
  for (int id = 0; id <= 5; ++id) {
    EXPECT_GT(cv::countNonZero(r.out.mask == id), 100) << "id " << id;
  }
  if (HasFailure()) WriteImages("renderer_mask", r.out, &r.ref);
}

TEST(RendererTest, SameInputsGiveIdenticalOutputs) {
  const Scene scene = BinScene();
  const CameraIntrinsics k = RealisticIntrinsics();
  Renderer renderer(k.width, k.height);
  const RenderOutput first = renderer.Render(scene.elements, k, BinCamera(), Light{});
  // Something else in between must leave no trace in the next render.
  const std::vector<RenderMesh> other(scene.elements.begin() + 2, scene.elements.end());
  Light light;
  light.direction_B = {0.0, 1.0, -1.0};
  renderer.Render(other, k, LookAt({-0.3, 0.2, 0.3}, {0.2, 0.0, 0.1}, Eigen::Vector3d::UnitZ()),
                  light, 0.1, 2.0);
  const RenderOutput second = renderer.Render(scene.elements, k, BinCamera(), Light{});
  EXPECT_TRUE(SameBytes(first.rgb, second.rgb));
  EXPECT_TRUE(SameBytes(first.depth, second.depth));
  EXPECT_TRUE(SameBytes(first.mask, second.mask));
  if (HasFailure()) {
    WriteImages("renderer_first", first, nullptr);
    WriteImages("renderer_second", second, nullptr);
  }
}

TEST(RendererTest, TwoRenderersInOneThreadAgree) {
  // Each Render makes its own context current, so interleaving is safe.
  const Scene scene = BinScene();
  const CameraIntrinsics k = RealisticIntrinsics();
  Renderer a(k.width, k.height);
  Renderer b(k.width, k.height);
  const RenderOutput from_a = a.Render(scene.elements, k, BinCamera(), Light{});
  const RenderOutput from_b = b.Render(scene.elements, k, BinCamera(), Light{});
  const RenderOutput again_a = a.Render(scene.elements, k, BinCamera(), Light{});
  EXPECT_TRUE(SameBytes(from_a.rgb, from_b.rgb));
  EXPECT_TRUE(SameBytes(from_a.depth, from_b.depth));
  EXPECT_TRUE(SameBytes(from_a.mask, from_b.mask));
  EXPECT_TRUE(SameBytes(from_a.rgb, again_a.rgb));
}

TEST(RendererTest, RejectsIntrinsicsOfAnotherSize) {
  const Scene scene = BinScene();
  Renderer renderer(640, 480);
  CameraIntrinsics k = RealisticIntrinsics();
  k.width = 320;
  k.height = 240;
  try {
    renderer.Render(scene.elements, k, BinCamera(), Light{});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("320x240"));
    EXPECT_THAT(e.what(), HasSubstr("640x480"));
  }
}

// A 0.2 m square facing a camera 0.5 m away, filling the image centre.
struct FacingQuad {
  TriangleMesh mesh = Quad({0, 0.1, 0}, {0, -0.1, 0}, {0, -0.1, 0.2}, {0, 0.1, 0.2});
  Eigen::Isometry3d X_BC = LookAt({-0.5, 0, 0.1}, {0, 0, 0.1}, Eigen::Vector3d::UnitZ());
};

TEST(RendererTest, HeadOnFaceIsBrighterThanGrazingLight) {
  const FacingQuad quad;
  const CameraIntrinsics k = RealisticIntrinsics();
  Renderer renderer(k.width, k.height);
  const std::vector<RenderMesh> elements = {{&quad.mesh, {0.6f, 0.6f, 0.6f}, 7}};
  Light head_on;
  head_on.direction_B = {1.0, 0.0, 0.0};  // travels along the view direction
  head_on.ambient = 0.2;
  head_on.intensity = 0.7;
  Light grazing = head_on;
  grazing.direction_B = {0.05, 0.0, -1.0};  // nearly parallel to the face
  const RenderOutput lit = renderer.Render(elements, k, quad.X_BC, head_on);
  const RenderOutput dim = renderer.Render(elements, k, quad.X_BC, grazing);
  const cv::Vec3b lit_px = lit.rgb.at<cv::Vec3b>(240, 320);
  const cv::Vec3b dim_px = dim.rgb.at<cv::Vec3b>(240, 320);
  EXPECT_GT(lit_px[1], dim_px[1] + 50);
  // Expected values (±1 for rounding): 0.6 * (0.2 + 0.7 * n.l) * 255.
  EXPECT_NEAR(lit_px[1], 0.6 * (0.2 + 0.7) * 255, 1.0);
  EXPECT_NEAR(dim_px[1], 0.6 * (0.2 + 0.7 * 0.05 / std::hypot(0.05, 1.0)) * 255, 1.0);
  if (HasFailure()) {
    WriteImages("renderer_lit", lit, nullptr);
    WriteImages("renderer_dim", dim, nullptr);
  }
}

TEST(RendererTest, BackFacingSideIsLitTheSame) {
  FacingQuad quad;
  FacingQuad flipped;
  for (Eigen::Vector3i& t : flipped.mesh.triangles) std::swap(t[1], t[2]);
  const CameraIntrinsics k = RealisticIntrinsics();
  Renderer renderer(k.width, k.height);
  Light light;
  light.direction_B = {1.0, 0.2, -0.3};
  const RenderOutput front =
      renderer.Render({{&quad.mesh, {0.6f, 0.6f, 0.6f}, 7}}, k, quad.X_BC, light);
  const RenderOutput back =
      renderer.Render({{&flipped.mesh, {0.6f, 0.6f, 0.6f}, 7}}, k, quad.X_BC, light);
  EXPECT_EQ(front.rgb.at<cv::Vec3b>(240, 320), back.rgb.at<cv::Vec3b>(240, 320));
  EXPECT_GT(front.rgb.at<cv::Vec3b>(240, 320)[0], 100);
}

TEST(RendererTest, ColourIsBgrAndBackgroundIsDarkGrey) {
  const FacingQuad quad;
  const CameraIntrinsics k = RealisticIntrinsics();
  Renderer renderer(k.width, k.height);
  const RenderOutput out =
      renderer.Render({{&quad.mesh, {1.0f, 0.0f, 0.0f}, 3}}, k, quad.X_BC, Light{});
  const cv::Vec3b centre = out.rgb.at<cv::Vec3b>(240, 320);
  EXPECT_EQ(centre[0], 0);   // blue
  EXPECT_EQ(centre[1], 0);   // green
  EXPECT_GT(centre[2], 50);  // red
  EXPECT_EQ(out.mask.at<uint8_t>(240, 320), 3);
  EXPECT_NEAR(out.depth.at<float>(240, 320), 0.5, 1e-5);
  // Corner: background.
  const cv::Vec3b corner = out.rgb.at<cv::Vec3b>(0, 0);
  EXPECT_EQ(corner[0], corner[1]);
  EXPECT_EQ(corner[1], corner[2]);
  EXPECT_GT(corner[0], 0);
  EXPECT_LT(corner[0], 64);
  EXPECT_EQ(out.mask.at<uint8_t>(0, 0), 0);
  EXPECT_EQ(out.depth.at<float>(0, 0), 0.0f);
}

TEST(RendererTest, ImageRowZeroIsTheTop) {
  // Only the upper half of the quad (z > 0.1, i.e. above the optical axis) is
  // kept, so only rows v < cy may be covered.
  FacingQuad quad;
  quad.mesh = Quad({0, 0.1, 0.1}, {0, -0.1, 0.1}, {0, -0.1, 0.2}, {0, 0.1, 0.2});
  const CameraIntrinsics k = RealisticIntrinsics();
  Renderer renderer(k.width, k.height);
  const RenderOutput out =
      renderer.Render({{&quad.mesh, {0.5f, 0.5f, 0.5f}, 1}}, k, quad.X_BC, Light{});
  EXPECT_EQ(out.mask.at<uint8_t>(180, 320), 1);
  EXPECT_EQ(out.mask.at<uint8_t>(300, 320), 0);
}

TEST(RendererTest, DepthBeyondFarReadsZero) {
  const FacingQuad quad;
  const CameraIntrinsics k = RealisticIntrinsics();
  Renderer renderer(k.width, k.height);
  const RenderOutput out =
      renderer.Render({{&quad.mesh, {0.5f, 0.5f, 0.5f}, 1}}, k, quad.X_BC, Light{}, 0.05, 0.4);
  EXPECT_EQ(cv::countNonZero(out.depth), 0);
  EXPECT_EQ(cv::countNonZero(out.mask), 0);
}

TEST(RendererTest, RejectsNonFiniteVertex) {
  FacingQuad quad;
  quad.mesh.vertices[2].y() = std::nan("");
  Renderer renderer(640, 480);
  try {
    renderer.Render({{&quad.mesh, {0.5f, 0.5f, 0.5f}, 1}}, RealisticIntrinsics(), quad.X_BC,
                    Light{});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("meshes[0] vertex 2 is non-finite"));
  }
}

TEST(RendererTest, RejectsNearNotBelowFar) {
  const FacingQuad quad;
  Renderer renderer(640, 480);
  try {
    renderer.Render({{&quad.mesh, {0.5f, 0.5f, 0.5f}, 1}}, RealisticIntrinsics(), quad.X_BC,
                    Light{}, 2.0, 1.0);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("near_m = 2"));
    EXPECT_THAT(e.what(), HasSubstr("0 < near_m < far_m"));
  }
}

}  // namespace
}  // namespace stowsim::sim
