aplod_library(lod
  SOURCES
    file_io.cpp
    gen_surfaces.cpp
    material.cpp
    mesh.cpp
    mesh_clean.cpp
    mesh_graph.cpp
    mesh_io.cpp
    read_obj.cpp
    read_off.cpp
    read_ply.cpp
    read_stl.cpp
    text_scan.cpp
    texture.cpp
    topology.cpp
  DEPS aplod::prefilter glm::glm TBB::tbb
  PRIVATE_DEPS nlohmann_json::nlohmann_json OpenImageIO::OpenImageIO)
