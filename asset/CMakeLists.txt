aplod_library(asset
  SOURCES asset_dir.cpp asset_folder.cpp camera.cpp lod_selection.cpp manifest.cpp map_file.cpp
  DEPS aplod::atlas aplod::lod aplod::mesh
  PRIVATE_DEPS nlohmann_json::nlohmann_json OpenImageIO::OpenImageIO)
