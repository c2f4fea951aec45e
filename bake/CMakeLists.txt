aplod_library(bake
  SOURCES ray_scene.cpp
  DEPS aplod::lod embree)
