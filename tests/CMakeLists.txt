include(GoogleTest)

# aplod_test(NAME SOURCES... DEPS... LABEL L): one GoogleTest binary, each test case a ctest
# test labelled L (`ctest -L L` runs one group). Tests find the repository (data/) and the
# aplod binary through these definitions; the meshes outside the repository through
# APLOD_SHARED_DATA or ../shared/data.
function(aplod_test name)
  cmake_parse_arguments(ARG "" "LABEL" "SOURCES;DEPS;ENVIRONMENT" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE APLOD_SOURCE_DIR="${PROJECT_SOURCE_DIR}" APLOD_BINARY="$<TARGET_FILE:aplod>")
  aplod_apply_options(${name})
  # One label per binary: gtest_discover_tests flattens a list-valued property.
  set(properties LABELS ${ARG_LABEL})
  if(ARG_ENVIRONMENT)
    list(APPEND properties ENVIRONMENT "${ARG_ENVIRONMENT}")
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
endfunction()

aplod_test(util_tests
  SOURCES util/check_test.cpp util/json_number_test.cpp util/memory_test.cpp util/sha256_test.cpp
  DEPS aplod::util
  LABEL util)

aplod_test(prefilter_tests
  SOURCES
    prefilter/brdf_test.cpp
    prefilter/color_test.cpp
    prefilter/gltf_material_test.cpp
    prefilter/horizon_test.cpp
    prefilter/material_moments_test.cpp
    prefilter/storage_test.cpp
    prefilter/oracle_surfaces.cpp
    prefilter/texel_moments_test.cpp
    prefilter/variants_oracle_test.cpp
    prefilter/variants_test.cpp
  DEPS aplod::prefilter
  LABEL prefilter)

aplod_test(mesh_tests
  SOURCES
    mesh/material_file_test.cpp
    mesh/gltf_input_test.cpp
    mesh/mesh_clean_test.cpp
    mesh/mesh_io_test.cpp
    mesh/shared_meshes_test.cpp
    mesh/topology_test.cpp
  DEPS aplod::mesh aplod::gen OpenMeshCore nlohmann_json::nlohmann_json
  LABEL mesh)
# GCC 12 warns falsely inside OpenMesh's property headers (docs/DEPENDENCIES.md, pitfall 8).
set_source_files_properties(mesh/shared_meshes_test.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)

aplod_test(gen_tests
  SOURCES gen/surfaces_test.cpp
  DEPS aplod::gen
  LABEL gen)

aplod_test(lod_tests
  SOURCES lod/lod_chain_test.cpp lod/quadric_simplify_test.cpp
  DEPS aplod::lod aplod::gen
  LABEL lod)

aplod_test(atlas_tests
  SOURCES atlas/atlas_test.cpp
  DEPS aplod::atlas aplod::lod aplod::gen
  LABEL atlas)

aplod_test(asset_tests
  SOURCES asset/asset_folder_test.cpp asset/camera_test.cpp asset/lod_selection_test.cpp asset/map_file_test.cpp
  DEPS aplod::pipeline aplod::gen nlohmann_json::nlohmann_json
  LABEL asset)

aplod_test(bake_tests
  SOURCES bake/bake_asset_test.cpp bake/bake_maps_test.cpp bake/fine_surface_test.cpp bake/map_memory_test.cpp
          bake/horizon_search_test.cpp bake/ray_scene_test.cpp bake/texel_raster_test.cpp
  DEPS aplod::pipeline aplod::gen
  LABEL bake)

aplod_test(gltf_tests
  SOURCES gltf/gltf_browser_test.cpp gltf/gltf_export_test.cpp gltf/gltf_validator_test.cpp
  DEPS aplod::gltf aplod::verify aplod::pipeline aplod::gen nlohmann_json::nlohmann_json
  LABEL gltf)
# The npm test tools (tests/gltf/js): their manifests and scripts copied into the build folder,
# where scripts/setup.sh test runs `npm ci`; the tests find them there.
set(APLOD_JS_DIR ${CMAKE_BINARY_DIR}/js)
foreach(file IN ITEMS package.json package-lock.json render.mjs validate.mjs ktx2.mjs)
  configure_file(gltf/js/${file} ${APLOD_JS_DIR}/${file} COPYONLY)
endforeach()
target_compile_definitions(gltf_tests PRIVATE APLOD_JS_DIR="${APLOD_JS_DIR}")

aplod_test(verify_tests
  SOURCES verify/gltf_sampler_test.cpp verify/image_metrics_test.cpp verify/map_sampler_test.cpp
          verify/reference_renderer_test.cpp verify/sweep_test.cpp
  DEPS aplod::verify aplod::pipeline aplod::gen OpenImageIO::OpenImageIO
  LABEL verify)

# Mesa's llvmpipe keeps some driver state until exit, which LeakSanitizer reports as
# leaks inside the driver (not ours); the sanitizer build checks the viewer for the rest.
set(viewer_test_environment "")
if(APLOD_SANITIZE)
  set(viewer_test_environment "ASAN_OPTIONS=detect_leaks=0")
endif()
aplod_test(viewer_tests
  SOURCES viewer/gl_context_test.cpp viewer/screenshot_test.cpp viewer/shader_variants_test.cpp viewer/view_renderer_test.cpp
  DEPS aplod::viewer aplod::verify aplod::pipeline aplod::gen GLEW::GLEW OpenGL::OpenGL
  LABEL viewer
  ENVIRONMENT ${viewer_test_environment})

aplod_test(pipeline_tests
  SOURCES pipeline/memory_model_test.cpp
  DEPS aplod::pipeline
  LABEL pipeline)

# aplod batch through the binary: lists, the local pool, and a real Slurm cluster the test
# starts and stops (skipped where slurm-wlm and munge are missing).
aplod_test(batch_tests
  SOURCES pipeline/batch_test.cpp pipeline/batch_slurm_test.cpp
  DEPS aplod::pipeline nlohmann_json::nlohmann_json
  LABEL batch)

aplod_test(cli_tests
  SOURCES cli/cli_test.cpp
  DEPS aplod::pipeline aplod::verify aplod::viewer nlohmann_json::nlohmann_json
  LABEL cli)
add_dependencies(cli_tests aplod)

# The fault-injection shim (LD_PRELOAD): the N-th write to a file fails.
add_library(aplod_fail_writes SHARED cli/fail_writes.cpp)
target_link_libraries(aplod_fail_writes PRIVATE ${CMAKE_DL_LIBS})

aplod_test(reliability_tests
  SOURCES cli/reliability_test.cpp
  DEPS aplod::util nlohmann_json::nlohmann_json
  LABEL cli)
add_dependencies(reliability_tests aplod aplod_fail_writes)
target_compile_definitions(reliability_tests PRIVATE APLOD_FAIL_WRITES="$<TARGET_FILE:aplod_fail_writes>")

aplod_test(stress_tests
  SOURCES stress/stress_test.cpp
  DEPS aplod::verify aplod::pipeline aplod::gen
  LABEL stress)

# The link graph of the module libraries, for the layout test: "module: lib;lib;..." per
# library (their direct links, PUBLIC and PRIVATE).
get_property(aplod_modules GLOBAL PROPERTY APLOD_MODULES)
set(link_graph "")
foreach(module IN LISTS aplod_modules)
  string(APPEND link_graph "${module}: $<TARGET_PROPERTY:aplod_${module},LINK_LIBRARIES>\n")
endforeach()
foreach(objects IN ITEMS lod_cgal atlas_cgal)
  string(APPEND link_graph "${objects}: $<TARGET_PROPERTY:aplod_${objects},LINK_LIBRARIES>\n")
endforeach()
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/layout/links.txt CONTENT "${link_graph}")

aplod_test(layout_tests
  SOURCES layout/layout_test.cpp
  DEPS
  LABEL layout)
target_compile_definitions(layout_tests PRIVATE APLOD_LINK_GRAPH="${CMAKE_BINARY_DIR}/layout/links.txt")
