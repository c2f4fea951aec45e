aplod_library(mesh
  SOURCES
    material_file.cpp
    mesh.cpp
    mesh_clean.cpp
    mesh_graph.cpp
    mesh_io.cpp
    texture.cpp
    topology.cpp
    io/read_obj.cpp
    io/read_off.cpp
    io/read_ply.cpp
    io/read_gltf.cpp
    io/read_stl.cpp
    io/write_ply.cpp
  DEPS aplod::util aplod::prefilter glm::glm
  PRIVATE_DEPS nlohmann_json::nlohmann_json OpenImageIO::OpenImageIO TinyGLTF::TinyGLTF)
