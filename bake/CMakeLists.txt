aplod_library(bake
  SOURCES bake_asset.cpp bake_maps.cpp fine_surface.cpp horizon_search.cpp map_memory.cpp map_selection.cpp ray_scene.cpp texel_raster.cpp
  DEPS aplod::asset aplod::prefilter embree
  PRIVATE_DEPS TBB::tbb)
