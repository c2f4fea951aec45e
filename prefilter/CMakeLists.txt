aplod_library(prefilter
  SOURCES color.cpp
  DEPS glm::glm)
