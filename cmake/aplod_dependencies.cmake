# Every dependency is a Debian package (scripts/packages.txt); nothing is downloaded.
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(TinyGLTF 2.7 REQUIRED)
find_package(TBB REQUIRED)
find_package(embree 3.13 REQUIRED)
# OpenMesh ships no version file: no version argument.
find_package(OpenMesh REQUIRED)
find_package(CGAL 5.5 REQUIRED)
find_package(Eigen3 3.3 REQUIRED)
include(CGAL_Eigen3_support)  # Garland-Heckbert quadrics and the LSCM solve with Eigen
# SHA-256 of the source mesh and the reference cache keys (EVP, libcrypto).
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)

find_package(OpenImageIO 2.4 REQUIRED)
# Debian's OpenImageIO target lists /usr/include/opencv4, which exists only with libopencv-dev.
get_target_property(_oiio_includes OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
if(_oiio_includes)
  list(FILTER _oiio_includes EXCLUDE REGEX "opencv")
  set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_includes}")
endif()

set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(glfw3 3.3 REQUIRED)
find_package(GLEW REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
# stb_rect_pack: Debian's libstb holds the implementations.
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

if(APLOD_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
# The peer `aplod bench` compares the simplifiers against.
find_package(meshoptimizer REQUIRED)
if(APLOD_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
