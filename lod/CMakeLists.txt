aplod_cgal_objects(aplod_lod_cgal SOURCES simplify_cgal.cpp surface_query.cpp)

aplod_library(lod
  SOURCES
    hausdorff.cpp
    lod_chain.cpp
    quadric_simplify.cpp
    simplify.cpp
    simplify_openmesh.cpp
    $<TARGET_OBJECTS:aplod_lod_cgal>
  DEPS aplod::mesh
  PRIVATE_DEPS OpenMeshCore OpenMeshTools TBB::tbb gmp mpfr)
# OpenMesh's decimater headers trip GCC 12's false -Wmaybe-uninitialized (docs/DEPENDENCIES.md, pitfall 8).
set_source_files_properties(simplify_openmesh.cpp PROPERTIES COMPILE_OPTIONS $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
