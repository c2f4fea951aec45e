aplod_library(gen
  SOURCES surfaces.cpp
  DEPS aplod::mesh
  PRIVATE_DEPS TBB::tbb)
