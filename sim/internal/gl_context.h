#pragma once
/// @file OpenGL entry points and small RAII helpers for an OSMesa core-profile
/// context. Everything GL-specific that sim/renderer.cc needs stops here.
///
/// libOSMesa exports the core gl* entry points directly, so prototypes are
/// enabled instead of loading functions through OSMesaGetProcAddress.

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <string>
#include <vector>

namespace stowsim::sim::internal {

/// An OSMesa OpenGL 3.3 core-profile context. The context renders into
/// framebuffer objects; its own window-system buffer is a 1x1 placeholder.
/// Not copyable; one per thread at a time may be current.
class OsMesaContext {
 public:
  /// Creates the context. Throws std::runtime_error if OSMesa cannot create a
  /// core-profile context of at least version 3.3.
  OsMesaContext();
  ~OsMesaContext();
  OsMesaContext(const OsMesaContext&) = delete;
  OsMesaContext& operator=(const OsMesaContext&) = delete;

  /// Makes this context current on the calling thread. Throws
  /// std::runtime_error on failure.
  void MakeCurrent();

 private:
  OSMesaContext context_ = nullptr;
  std::vector<unsigned char> placeholder_;  // 1x1 RGBA, required by OSMesaMakeCurrent
};

/// Compiles and links a GLSL program from vertex and fragment sources. Throws
/// std::runtime_error carrying the driver's info log on failure.
GLuint CompileProgram(const char* vertex_source, const char* fragment_source);

/// Throws std::runtime_error naming `where` and the GL error code if
/// glGetError() reports one.
void ThrowIfGlError(const std::string& where);

}  // namespace stowsim::sim::internal
