aplod_cgal_objects(aplod_atlas_cgal SOURCES lscm.cpp)

aplod_library(atlas
  SOURCES atlas.cpp charts.cpp pack.cpp parameterize.cpp $<TARGET_OBJECTS:aplod_atlas_cgal>
  DEPS aplod::mesh
  PRIVATE_DEPS PkgConfig::STB gmp mpfr)
