// An OpenGL 3.3 core context without a window: EGL on Mesa's surfaceless platform, drawing
// into a float framebuffer object. This is how the viewer's screenshot mode renders when no
// display is present (CI, servers); the interactive window uses GLFW.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <glm/vec4.hpp>

#include "util/result.h"

namespace aplod {

class OffscreenGl {
 public:
  // A current context with a width x height RGBA32F colour attachment (a fragment
  // shader's location 0), an R32F one for per-pixel flags (location 1: lod.frag marks the
  // pixels whose shading clamped a covariance) and a depth attachment, bound as the draw
  // framebuffer, or an error saying what EGL or GL refused.
  static Result<std::unique_ptr<OffscreenGl>> create(int width, int height);
  ~OffscreenGl();
  OffscreenGl(const OffscreenGl&) = delete;
  OffscreenGl& operator=(const OffscreenGl&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  std::string renderer() const;  // GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
  std::string version() const;   // GL_VERSION
  // The framebuffer's pixels, row 0 at the bottom (OpenGL's order).
  std::vector<glm::vec4> readPixels() const;
  // The flags attachment, in the same order.
  std::vector<float> readFlags() const;

 private:
  OffscreenGl() = default;
  void* display_ = nullptr;
  void* context_ = nullptr;
  unsigned framebuffer_ = 0, color_ = 0, flags_ = 0, depth_ = 0;
  int width_ = 0, height_ = 0;
};

// Compiles and links a vertex + fragment program; the error carries the GL info log.
Result<unsigned> linkProgram(const std::string& vertex_source, const std::string& fragment_source);

}  // namespace aplod
