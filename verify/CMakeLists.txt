aplod_library(verify
  SOURCES gltf_sampler.cpp image_metrics.cpp lod_renderer.cpp map_sampler.cpp reference_cache.cpp reference_renderer.cpp
          report_html.cpp report_panels.cpp
          report_strips.cpp sweep.cpp
  DEPS aplod::bake aplod::asset aplod::gltf aplod::prefilter
  PRIVATE_DEPS TBB::tbb)
