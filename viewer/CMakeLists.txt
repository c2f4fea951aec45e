aplod_library(viewer
  SOURCES gl_context.cpp
  DEPS aplod::lod glm::glm
  PRIVATE_DEPS GLEW::GLEW OpenGL::OpenGL OpenGL::EGL)
