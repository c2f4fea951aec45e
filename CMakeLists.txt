cmake_minimum_required(VERSION 3.25)
project(aplod VERSION 0.1.0 DESCRIPTION "appearance-preserving LOD" LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(APLOD_BUILD_TESTS "Build the GoogleTest suite" ON)
option(APLOD_BUILD_BENCH "Build the Google Benchmark benchmarks" ON)
option(APLOD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(APLOD_FUZZ "Build the libFuzzer targets in fuzz/ (clang; instruments every aplod library)" OFF)

find_program(APLOD_CCACHE ccache)
if(APLOD_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${APLOD_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${APLOD_CCACHE})
endif()

include(cmake/aplod_dependencies.cmake)
include(cmake/aplod_target.cmake)

# The modules in data-flow order (README, Layout): each links only those before it, and
# tests/layout checks that every include and every link keeps to that order.
set(APLOD_MODULE_ORDER util prefilter mesh gen lod atlas asset bake gltf verify viewer pipeline bench cli)
foreach(module IN LISTS APLOD_MODULE_ORDER)
  add_subdirectory(${module})
endforeach()

if(APLOD_FUZZ)
  add_subdirectory(fuzz)
endif()

if(APLOD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
