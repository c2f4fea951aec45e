aplod_library(bake
  SOURCES bake_asset.cpp bake_maps.cpp fine_surface.cpp ray_scene.cpp
  DEPS aplod::lod embree TBB::tbb)
