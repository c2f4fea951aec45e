aplod_library(pipeline
  SOURCES batch.cpp batch_files.cpp batch_slurm.cpp build.cpp memory_model.cpp
  DEPS aplod::verify aplod::bake aplod::asset aplod::lod aplod::mesh
  PRIVATE_DEPS TBB::tbb)
