aplod_library(verify
  SOURCES camera.cpp image_io.cpp image_metrics.cpp render.cpp report_html.cpp sweep.cpp
  DEPS aplod::bake aplod::prefilter glm::glm TBB::tbb
  PRIVATE_DEPS OpenImageIO::OpenImageIO)
