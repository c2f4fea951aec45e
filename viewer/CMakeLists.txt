# The GLSL sources become string constants of a generated header (re-generated when they change).
set(_shader_dir ${CMAKE_CURRENT_SOURCE_DIR}/shaders)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_shader_dir}/variants.glsl ${_shader_dir}/lod.vert ${_shader_dir}/lod.frag
  ${_shader_dir}/shadow.vert ${_shader_dir}/shadow.frag)
file(READ ${_shader_dir}/variants.glsl APLOD_VARIANTS_GLSL)
file(READ ${_shader_dir}/lod.vert APLOD_LOD_VERT)
file(READ ${_shader_dir}/lod.frag APLOD_LOD_FRAG)
file(READ ${_shader_dir}/shadow.vert APLOD_SHADOW_VERT)
file(READ ${_shader_dir}/shadow.frag APLOD_SHADOW_FRAG)
configure_file(${_shader_dir}/viewer_shaders.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/viewer/viewer_shaders.h @ONLY)

aplod_library(viewer
  SOURCES gl_context.cpp screenshot.cpp view_renderer.cpp view_state.cpp window.cpp
  DEPS aplod::asset aplod::mesh aplod::prefilter glm::glm
  PRIVATE_DEPS GLEW::GLEW OpenGL::OpenGL OpenGL::EGL glfw PkgConfig::IMGUI)
# The generated header (viewer/viewer_shaders.h) is public: the shader tests compile its sources.
target_include_directories(aplod_viewer PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
