aplod_library(verify
  SOURCES camera.cpp image_metrics.cpp render.cpp
  DEPS aplod::bake aplod::prefilter glm::glm TBB::tbb)
