aplod_library(cli
  SOURCES args.cpp cli_table.cpp cmd_batch.cpp cmd_bench.cpp cmd_build.cpp cmd_demo.cpp cmd_export.cpp cmd_gen.cpp cmd_info.cpp cmd_sweep.cpp
          cmd_view.cpp
          output.cpp
  DEPS aplod::bench aplod::pipeline aplod::verify aplod::viewer aplod::gen aplod::gltf
  PRIVATE_DEPS nlohmann_json::nlohmann_json TBB::tbb)
target_compile_definitions(aplod_cli PRIVATE APLOD_VERSION="${PROJECT_VERSION}" APLOD_DATA_DIR="${PROJECT_SOURCE_DIR}/data" APLOD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(aplod main.cpp)
target_link_libraries(aplod PRIVATE aplod::cli TBB::tbb)
aplod_apply_options(aplod)
