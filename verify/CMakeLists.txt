aplod_library(verify
  SOURCES image_metrics.cpp
  DEPS glm::glm)
