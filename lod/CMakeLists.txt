# CGAL adds -frounding-math to whatever links it, and its headers are heavy: its few users
# are an object library of their own (DEPENDENCIES.md, pitfall 5).
find_package(CGAL 5.5 REQUIRED)
find_package(Eigen3 3.3 REQUIRED)
include(CGAL_Eigen3_support)  # Garland-Heckbert quadrics and LSCM solve with Eigen
add_library(aplod_lod_cgal OBJECT atlas_lscm.cpp simplify_cgal.cpp surface_query.cpp)
target_include_directories(aplod_lod_cgal PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(aplod_lod_cgal PRIVATE CGAL::CGAL CGAL::Eigen3_support glm::glm TBB::tbb)
aplod_apply_options(aplod_lod_cgal)
# CGAL's own headers trip GCC 12's -Wmaybe-uninitialized (DEPENDENCIES.md, pitfall 8).
target_compile_options(aplod_lod_cgal PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)

aplod_library(lod
  SOURCES
    asset.cpp
    atlas.cpp
    build.cpp
    file_io.cpp
    gen_surfaces.cpp
    lod_chain.cpp
    map_file.cpp
    material.cpp
    memory_budget.cpp
    mesh.cpp
    mesh_clean.cpp
    mesh_graph.cpp
    mesh_io.cpp
    read_obj.cpp
    read_off.cpp
    read_ply.cpp
    quadric_simplify.cpp
    read_stl.cpp
    sha256.cpp
    simplify.cpp
    text_scan.cpp
    texture.cpp
    topology.cpp
    $<TARGET_OBJECTS:aplod_lod_cgal>
  DEPS aplod::prefilter glm::glm TBB::tbb
  PRIVATE_DEPS nlohmann_json::nlohmann_json OpenImageIO::OpenImageIO OpenMeshCore OpenMeshTools gmp mpfr PkgConfig::STB)
# OpenMesh's decimater headers trip the same false warning.
set_source_files_properties(simplify.cpp PROPERTIES COMPILE_OPTIONS $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
