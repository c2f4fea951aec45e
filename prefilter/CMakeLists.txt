aplod_library(prefilter
  SOURCES brdf.cpp color.cpp ggx.cpp gltf_material.cpp horizon.cpp storage.cpp texel_moments.cpp variants.cpp
  DEPS glm::glm)
