aplod_library(pipeline
  SOURCES build.cpp memory_model.cpp
  DEPS aplod::bake aplod::asset aplod::lod aplod::mesh)
