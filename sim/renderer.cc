#include "sim/renderer.h"

#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

#include "sim/internal/gl_camera.h"
#include "sim/internal/gl_context.h"
#include "sim/internal/surface_shaders.h"

namespace stowsim::sim {

void SetRenderThreads(int threads) {
  const std::string n = std::to_string(threads);
  setenv("LP_NUM_THREADS", n.c_str(), 1);  // read by llvmpipe when a context is created
  cv::setNumThreads(threads);
}

namespace {

using internal::ThrowIfGlError;

// One vertex of the triangle soup: every triangle gets its own three vertices,
// all carrying the face normal. Per-mesh terms are uniforms, one draw per mesh.
struct Vertex {
  float p_B[3];
  float n_B[3];
};

// Dark grey background, in the shader's B, G, R, A channel order.
constexpr GLfloat kBackground[4] = {0.1f, 0.1f, 0.1f, 1.0f};

std::string SizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

void ValidateInputs(const std::vector<RenderMesh>& meshes, const CameraIntrinsics& intrinsics,
                    int width, int height, const Eigen::Isometry3d& X_BC, const Light& light,
                    double near_m, double far_m) {
  if (intrinsics.width != width || intrinsics.height != height) {
    throw std::invalid_argument("Renderer::Render: intrinsics size " +
                                SizeText(intrinsics.width, intrinsics.height) +
                                " does not match the renderer size " + SizeText(width, height));
  }
  if (!(intrinsics.fx > 0.0) || !(intrinsics.fy > 0.0) || !std::isfinite(intrinsics.fx) ||
      !std::isfinite(intrinsics.fy) || !std::isfinite(intrinsics.cx) ||
      !std::isfinite(intrinsics.cy)) {
    std::ostringstream message;
    message << "Renderer::Render: intrinsics fx = " << intrinsics.fx << ", fy = " << intrinsics.fy
            << ", cx = " << intrinsics.cx << ", cy = " << intrinsics.cy
            << ", focal lengths must be finite and > 0 and the centre finite";
    throw std::invalid_argument(message.str());
  }
  if (!(near_m > 0.0) || !(far_m > near_m) || !std::isfinite(far_m)) {
    std::ostringstream message;
    message << "Renderer::Render: near_m = " << near_m << ", far_m = " << far_m
            << ", must satisfy 0 < near_m < far_m < inf";
    throw std::invalid_argument(message.str());
  }
  if (!X_BC.matrix().allFinite()) {
    throw std::invalid_argument("Renderer::Render: X_BC has non-finite entries");
  }
  if (!light.direction_B.allFinite() || light.direction_B.norm() < 1e-12) {
    throw std::invalid_argument(
        "Renderer::Render: light.direction_B must be a finite non-zero vector");
  }
  for (size_t m = 0; m < meshes.size(); ++m) {
    const TriangleMesh* mesh = meshes[m].mesh;
    if (mesh == nullptr) {
      throw std::invalid_argument("Renderer::Render: meshes[" + std::to_string(m) +
                                  "].mesh is null");
    }
    const int look = static_cast<int>(meshes[m].look);
    if (look < static_cast<int>(SurfaceLook::kFlat) ||
        look > static_cast<int>(SurfaceLook::kPlastic)) {
      throw std::invalid_argument("Renderer::Render: meshes[" + std::to_string(m) + "].look = " +
                                  std::to_string(look) + ", must be a SurfaceLook value");
    }
    if (!meshes[m].X_BO.matrix().allFinite() || !meshes[m].size_O.allFinite() ||
        meshes[m].size_O.minCoeff() < 0.0f) {
      throw std::invalid_argument("Renderer::Render: meshes[" + std::to_string(m) +
                                  "] X_BO or size_O is non-finite or size_O negative, must be "
                                  "finite with size_O >= 0");
    }
    const int num_vertices = static_cast<int>(mesh->vertices.size());
    for (int i = 0; i < num_vertices; ++i) {
      if (!mesh->vertices[i].allFinite()) {
        throw std::invalid_argument("Renderer::Render: meshes[" + std::to_string(m) + "] vertex " +
                                    std::to_string(i) +
                                    " is non-finite, coordinates must be finite");
      }
    }
    for (size_t t = 0; t < mesh->triangles.size(); ++t) {
      const Eigen::Vector3i& tri = mesh->triangles[t];
      if (tri.minCoeff() < 0 || tri.maxCoeff() >= num_vertices) {
        throw std::invalid_argument(
            "Renderer::Render: meshes[" + std::to_string(m) + "] triangle " + std::to_string(t) +
            " indexes vertex " +
            std::to_string(tri.minCoeff() < 0 ? tri.minCoeff() : tri.maxCoeff()) +
            ", must be in [0, " + std::to_string(num_vertices) + ")");
      }
    }
  }
}

}  // namespace

struct Renderer::Impl {
  Impl(int w, int h) : width(w), height(h) {}

  int width;
  int height;
  internal::OsMesaContext context;
  // One program per SurfaceLook, the look a compile-time constant, so each
  // fragment runs only its own look's code (llvmpipe evaluates both sides of
  // a branch on a uniform).
  struct Program {
    GLuint id = 0;
    GLint clip_from_B = -1, O_from_B = -1, p_BC = -1, to_light_B = -1, ambient = -1, intensity = -1,
          seed = -1, base_color = -1, half_size_O = -1, mask_value = -1;
  };
  static constexpr int kNumLooks = static_cast<int>(SurfaceLook::kPlastic) + 1;
  Program programs[kNumLooks];
  GLuint framebuffer = 0;
  GLuint color_buffer = 0;
  GLuint mask_buffer = 0;
  GLuint depth_buffer = 0;
  GLuint vertex_array = 0;
  GLuint vertex_buffer = 0;
  // Scratch storage, fully rewritten by every Render (kept only to avoid
  // reallocating; it never carries data from one call to the next).
  std::vector<Vertex> vertices;
  cv::Mat rgba;  // CV_8UC4 readback of the colour buffer

  void CreateGlObjects();
  void ReleaseGlObjects();
};

void Renderer::Impl::CreateGlObjects() {
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
  if (width > max_size || height > max_size) {
    throw std::invalid_argument("Renderer: image size " + SizeText(width, height) +
                                " exceeds GL_MAX_RENDERBUFFER_SIZE " + std::to_string(max_size));
  }

  const std::string fragment = internal::kSurfaceFragmentShader;
  const size_t after_version = fragment.find('\n') + 1;
  for (int look = 0; look < kNumLooks; ++look) {
    const std::string source = fragment.substr(0, after_version) + "#define LOOK " +
                               std::to_string(look) + "\n" + fragment.substr(after_version);
    Program& p = programs[look];
    p.id = internal::CompileProgram(internal::kSurfaceVertexShader, source.c_str());
    p.clip_from_B = glGetUniformLocation(p.id, "clip_from_B");
    p.O_from_B = glGetUniformLocation(p.id, "O_from_B");
    p.p_BC = glGetUniformLocation(p.id, "p_BC");
    p.to_light_B = glGetUniformLocation(p.id, "to_light_B");
    p.ambient = glGetUniformLocation(p.id, "ambient");
    p.intensity = glGetUniformLocation(p.id, "intensity");
    p.seed = glGetUniformLocation(p.id, "seed");
    p.base_color = glGetUniformLocation(p.id, "base_color");
    p.half_size_O = glGetUniformLocation(p.id, "half_size_O");
    p.mask_value = glGetUniformLocation(p.id, "mask_value");
  }

  glGenRenderbuffers(1, &color_buffer);
  glBindRenderbuffer(GL_RENDERBUFFER, color_buffer);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  glGenRenderbuffers(1, &mask_buffer);
  glBindRenderbuffer(GL_RENDERBUFFER, mask_buffer);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_R8, width, height);
  glGenRenderbuffers(1, &depth_buffer);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_buffer);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, width, height);
  glBindRenderbuffer(GL_RENDERBUFFER, 0);

  glGenFramebuffers(1, &framebuffer);
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_buffer);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_RENDERBUFFER, mask_buffer);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_buffer);
  const GLenum draw_buffers[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  glDrawBuffers(2, draw_buffers);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    std::ostringstream message;
    message << "Renderer: framebuffer incomplete, status 0x" << std::hex << status;
    throw std::runtime_error(message.str());
  }

  glGenVertexArrays(1, &vertex_array);
  glGenBuffers(1, &vertex_buffer);
  glBindVertexArray(vertex_array);
  glBindBuffer(GL_ARRAY_BUFFER, vertex_buffer);
  const auto offset = [](size_t bytes) { return reinterpret_cast<const void*>(bytes); };
  constexpr GLsizei kStride = sizeof(Vertex);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, kStride, offset(offsetof(Vertex, p_B)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, kStride, offset(offsetof(Vertex, n_B)));

  // Fixed state: opaque, no culling (two-sided), no dithering, no multisampling.
  glViewport(0, 0, width, height);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  glDisable(GL_DITHER);
  glDisable(GL_MULTISAMPLE);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  ThrowIfGlError("Renderer setup");
}

void Renderer::Impl::ReleaseGlObjects() {
  if (vertex_buffer != 0) glDeleteBuffers(1, &vertex_buffer);
  if (vertex_array != 0) glDeleteVertexArrays(1, &vertex_array);
  if (framebuffer != 0) glDeleteFramebuffers(1, &framebuffer);
  if (color_buffer != 0) glDeleteRenderbuffers(1, &color_buffer);
  if (mask_buffer != 0) glDeleteRenderbuffers(1, &mask_buffer);
  if (depth_buffer != 0) glDeleteRenderbuffers(1, &depth_buffer);
  for (Program& p : programs) {
    if (p.id != 0) glDeleteProgram(p.id);
    p = Program{};
  }
  vertex_buffer = vertex_array = framebuffer = color_buffer = mask_buffer = depth_buffer = 0;
}

Renderer::Renderer(int width, int height) {
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("Renderer: image size " + SizeText(width, height) +
                                ", width and height must be > 0");
  }
  impl_ = std::make_unique<Impl>(width, height);
  try {
    impl_->CreateGlObjects();
  } catch (...) {
    impl_->ReleaseGlObjects();
    throw;
  }
}

Renderer::~Renderer() {
  if (impl_ == nullptr) return;
  try {
    impl_->context.MakeCurrent();
    impl_->ReleaseGlObjects();
  } catch (...) {
    // The context is destroyed below, which frees its objects anyway.
  }
}

RenderOutput Renderer::Render(const std::vector<RenderMesh>& meshes,
                              const CameraIntrinsics& intrinsics, const Eigen::Isometry3d& X_BC,
                              const Light& light, double near_m, double far_m) {
  Impl& impl = *impl_;
  ValidateInputs(meshes, intrinsics, impl.width, impl.height, X_BC, light, near_m, far_m);
  impl.context.MakeCurrent();

  // Triangle soup of every mesh, in one vertex buffer; mesh m is the range
  // [first_vertex[m], first_vertex[m + 1]).
  size_t num_triangles = 0;
  for (const RenderMesh& m : meshes) num_triangles += m.mesh->triangles.size();
  impl.vertices.resize(3 * num_triangles);
  std::vector<GLint> first_vertex(meshes.size() + 1, 0);
  Vertex* out = impl.vertices.data();
  for (size_t k = 0; k < meshes.size(); ++k) {
    const RenderMesh& m = meshes[k];
    first_vertex[k + 1] = first_vertex[k] + static_cast<GLint>(3 * m.mesh->triangles.size());
    for (const Eigen::Vector3i& tri : m.mesh->triangles) {
      const Eigen::Vector3d& a = m.mesh->vertices[tri[0]];
      const Eigen::Vector3d& b = m.mesh->vertices[tri[1]];
      const Eigen::Vector3d& c = m.mesh->vertices[tri[2]];
      // A degenerate triangle gets a zero normal: ambient only (it covers no pixels anyway).
      const Eigen::Vector3f n = (b - a).cross(c - a).normalized().cast<float>();
      for (const Eigen::Vector3d* p : {&a, &b, &c}) {
        *out = Vertex{
            {static_cast<float>(p->x()), static_cast<float>(p->y()), static_cast<float>(p->z())},
            {n.x(), n.y(), n.z()}};
        ++out;
      }
    }
  }

  const Eigen::Matrix4f clip_from_B =
      (internal::ClipFromCamera(intrinsics, near_m, far_m) * X_BC.inverse().matrix()).cast<float>();
  const Eigen::Vector3f p_BC = X_BC.translation().cast<float>();
  const Eigen::Vector3f to_light_B = (-light.direction_B.normalized()).cast<float>();

  glBindFramebuffer(GL_FRAMEBUFFER, impl.framebuffer);

  const GLfloat zero[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  const GLfloat far_depth = 1.0f;
  glClearBufferfv(GL_COLOR, 0, kBackground);
  glClearBufferfv(GL_COLOR, 1, zero);
  glClearBufferfv(GL_DEPTH, 0, &far_depth);

  if (num_triangles > 0) {
    glBindVertexArray(impl.vertex_array);
    glBindBuffer(GL_ARRAY_BUFFER, impl.vertex_buffer);
    // Re-specifying the whole store every call: nothing from a previous scene survives.
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(impl.vertices.size() * sizeof(Vertex)),
                 impl.vertices.data(), GL_STREAM_DRAW);
    // Last mesh first: scenes list walls before the items in front of them, so
    // the depth test rejects most hidden wall fragments before shading.
    for (size_t k = meshes.size(); k-- > 0;) {
      const RenderMesh& m = meshes[k];
      if (first_vertex[k + 1] == first_vertex[k]) continue;
      const Eigen::Matrix4f O_from_B = m.X_BO.inverse().matrix().cast<float>();
      const Eigen::Vector3f half_size_O = 0.5f * m.size_O;
      const Impl::Program& p = impl.programs[static_cast<int>(m.look)];
      glUseProgram(p.id);
      glUniformMatrix4fv(p.clip_from_B, 1, GL_FALSE, clip_from_B.data());
      glUniform3fv(p.p_BC, 1, p_BC.data());
      glUniform3fv(p.to_light_B, 1, to_light_B.data());
      glUniform1f(p.ambient, static_cast<float>(light.ambient));
      glUniform1f(p.intensity, static_cast<float>(light.intensity));
      glUniformMatrix4fv(p.O_from_B, 1, GL_FALSE, O_from_B.data());
      glUniform1ui(p.seed, m.texture_seed);
      glUniform3fv(p.base_color, 1, m.color.data());
      glUniform3fv(p.half_size_O, 1, half_size_O.data());
      glUniform1f(p.mask_value, static_cast<float>(m.id) / 255.0f);
      glDrawArrays(GL_TRIANGLES, first_vertex[k], first_vertex[k + 1] - first_vertex[k]);
    }
  }

  // Read back. GL rows come bottom-first, which is image row v = 0 first (see
  // ClipFromCamera), so no flip is needed.
  RenderOutput result;
  result.rgb.create(impl.height, impl.width, CV_8UC3);
  result.mask.create(impl.height, impl.width, CV_8UC1);
  result.depth.create(impl.height, impl.width, CV_32FC1);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  // The buffer's own RGBA layout reads back as a copy; OpenCV drops alpha
  // faster than Mesa's generic RGBA -> RGB packing.
  impl.rgba.create(impl.height, impl.width, CV_8UC4);
  glReadPixels(0, 0, impl.width, impl.height, GL_RGBA, GL_UNSIGNED_BYTE, impl.rgba.data);
  glReadBuffer(GL_COLOR_ATTACHMENT1);
  glReadPixels(0, 0, impl.width, impl.height, GL_RED, GL_UNSIGNED_BYTE, result.mask.data);
  float* depth = result.depth.ptr<float>();
  glReadPixels(0, 0, impl.width, impl.height, GL_DEPTH_COMPONENT, GL_FLOAT, depth);
  ThrowIfGlError("Renderer::Render");
  cv::cvtColor(impl.rgba, result.rgb, cv::COLOR_RGBA2RGB);

  internal::MetricDepthFromWindow(depth, static_cast<size_t>(impl.width) * impl.height, near_m,
                                  far_m);
  return result;
}

}  // namespace stowsim::sim
