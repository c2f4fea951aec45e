#include "viewer/gl_context.h"

#include <cstdio>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/glew.h>

namespace aplod {

namespace {

std::string eglError(const char* what) {
  char code[16];
  std::snprintf(code, sizeof(code), "0x%04X", static_cast<unsigned>(eglGetError()));
  return std::string("EGL: ") + what + " failed (error " + code + ")";
}

}  // namespace

Result<std::unique_ptr<OffscreenGl>> OffscreenGl::create(int width, int height) {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
    return Error{"OpenGL: framebuffer size " + std::to_string(width) + "x" + std::to_string(height) +
                 " is out of range"};
  auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!get_display) return Error{"EGL: eglGetPlatformDisplayEXT is not available"};
  EGLDisplay display = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (display == EGL_NO_DISPLAY) return Error{eglError("surfaceless display")};
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor)) return Error{eglError("eglInitialize")};
  if (!eglBindAPI(EGL_OPENGL_API)) return Error{eglError("eglBindAPI(OpenGL)")};
  const EGLint context_attributes[] = {
      EGL_CONTEXT_MAJOR_VERSION,           3,       EGL_CONTEXT_MINOR_VERSION, 3, EGL_CONTEXT_OPENGL_PROFILE_MASK,
      EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  // Surfaceless rendering needs no config (EGL_KHR_no_config_context).
  EGLContext context = eglCreateContext(display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, context_attributes);
  if (context == EGL_NO_CONTEXT) return Error{eglError("an OpenGL 3.3 core context")};
  std::unique_ptr<OffscreenGl> gl(new OffscreenGl());
  gl->display_ = display;
  gl->context_ = context;
  gl->width_ = width;
  gl->height_ = height;
  if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) return Error{eglError("eglMakeCurrent")};

  glewExperimental = GL_TRUE;
  const GLenum glew = glewInit();
  // Debian's GLEW looks for GLX and reports GLEW_ERROR_NO_GLX_DISPLAY on an EGL context,
  // although every GL entry point it loads works.
  if (glew != GLEW_OK && glew != GLEW_ERROR_NO_GLX_DISPLAY)
    return Error{std::string("GLEW: ") + reinterpret_cast<const char*>(glewGetErrorString(glew))};
  while (glGetError() != GL_NO_ERROR) {
  }

  glGenFramebuffers(1, &gl->framebuffer_);
  glBindFramebuffer(GL_FRAMEBUFFER, gl->framebuffer_);
  glGenRenderbuffers(1, &gl->color_);
  glBindRenderbuffer(GL_RENDERBUFFER, gl->color_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA32F, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, gl->color_);
  glGenRenderbuffers(1, &gl->flags_);
  glBindRenderbuffer(GL_RENDERBUFFER, gl->flags_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_R32F, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_RENDERBUFFER, gl->flags_);
  const GLenum draw_buffers[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  glDrawBuffers(2, draw_buffers);
  glGenRenderbuffers(1, &gl->depth_);
  glBindRenderbuffer(GL_RENDERBUFFER, gl->depth_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, gl->depth_);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    return Error{"OpenGL: the float framebuffer is incomplete"};
  glViewport(0, 0, width, height);
  return gl;
}

OffscreenGl::~OffscreenGl() {
  if (framebuffer_) {
    glDeleteFramebuffers(1, &framebuffer_);
    glDeleteRenderbuffers(1, &color_);
    glDeleteRenderbuffers(1, &flags_);
    glDeleteRenderbuffers(1, &depth_);
  }
  if (display_) {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (context_) eglDestroyContext(display_, context_);
    eglTerminate(display_);
  }
}

std::string OffscreenGl::renderer() const { return reinterpret_cast<const char*>(glGetString(GL_RENDERER)); }
std::string OffscreenGl::version() const { return reinterpret_cast<const char*>(glGetString(GL_VERSION)); }

std::vector<glm::vec4> OffscreenGl::readPixels() const {
  std::vector<glm::vec4> pixels(static_cast<size_t>(width_) * height_);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer_);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, width_, height_, GL_RGBA, GL_FLOAT, pixels.data());
  return pixels;
}

std::vector<float> OffscreenGl::readFlags() const {
  std::vector<float> flags(static_cast<size_t>(width_) * height_);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer_);
  glReadBuffer(GL_COLOR_ATTACHMENT1);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, width_, height_, GL_RED, GL_FLOAT, flags.data());
  return flags;
}

Result<unsigned> linkProgram(const std::string& vertex_source, const std::string& fragment_source) {
  auto compile = [](GLenum type, const std::string& source, GLuint& shader) -> std::string {
    shader = glCreateShader(type);
    const char* text = source.c_str();
    glShaderSource(shader, 1, &text, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (ok) return "";
    char log[4096] = {};
    glGetShaderInfoLog(shader, sizeof(log), nullptr, log);
    return std::string(type == GL_VERTEX_SHADER ? "vertex" : "fragment") + " shader: " + log;
  };
  GLuint vs = 0, fs = 0;
  std::string problem = compile(GL_VERTEX_SHADER, vertex_source, vs);
  if (problem.empty()) problem = compile(GL_FRAGMENT_SHADER, fragment_source, fs);
  if (!problem.empty()) {
    glDeleteShader(vs);
    glDeleteShader(fs);
    return Error{"GLSL: " + problem};
  }
  const GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    glGetProgramInfoLog(program, sizeof(log), nullptr, log);
    glDeleteProgram(program);
    return Error{std::string("GLSL: link: ") + log};
  }
  return static_cast<unsigned>(program);
}

}  // namespace aplod
