# The end-to-end benchmarks behind `aplod bench` (a library the CLI links), and Google
# Benchmark micro-benchmarks (built, never run by ctest: speed is measured here).
aplod_library(bench
  SOURCES bake_compare.cpp bench_report.cpp render_compare.cpp simplify_compare.cpp
  DEPS aplod::pipeline aplod::verify aplod::gen
  PRIVATE_DEPS meshoptimizer::meshoptimizer TBB::tbb)
target_compile_definitions(aplod_bench PRIVATE APLOD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(APLOD_BUILD_BENCH)
  add_executable(mesh_io_bench mesh_io_bench.cpp)
  target_link_libraries(mesh_io_bench PRIVATE aplod::gen aplod::mesh OpenMeshCore benchmark::benchmark)
  aplod_apply_options(mesh_io_bench)
  # GCC 12 warns falsely inside OpenMesh's property headers (docs/DEPENDENCIES.md, pitfall 8).
  target_compile_options(mesh_io_bench PRIVATE -Wno-maybe-uninitialized)

  add_executable(sampler_bench sampler_bench.cpp)
  target_link_libraries(sampler_bench PRIVATE aplod::pipeline aplod::verify aplod::gen OpenImageIO::OpenImageIO benchmark::benchmark)
  aplod_apply_options(sampler_bench)

  add_executable(simplify_bench simplify_bench.cpp)
  target_link_libraries(simplify_bench PRIVATE aplod::bench aplod::gen benchmark::benchmark TBB::tbb)
  aplod_apply_options(simplify_bench)

  add_executable(render_bench render_bench.cpp)
  target_link_libraries(render_bench PRIVATE aplod::bench aplod::gen benchmark::benchmark)
  aplod_apply_options(render_bench)

  add_executable(shading_bench shading_bench.cpp)
  target_link_libraries(shading_bench PRIVATE aplod::prefilter benchmark::benchmark)
  aplod_apply_options(shading_bench)
endif()
