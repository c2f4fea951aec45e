aplod_library(gltf
  SOURCES glb_writer.cpp gltf_export.cpp gltf_mesh.cpp gltf_textures.cpp ktx2_writer.cpp
  DEPS aplod::asset aplod::prefilter nlohmann_json::nlohmann_json
  PRIVATE_DEPS TBB::tbb)
