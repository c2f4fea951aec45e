add_library(aplod_cli STATIC args.cpp cli_table.cpp cmd_bench.cpp cmd_build.cpp cmd_demo.cpp cmd_gen.cpp cmd_info.cpp cmd_sweep.cpp cmd_view.cpp output.cpp)
target_include_directories(aplod_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(aplod_cli PUBLIC aplod::bake aplod::lod aplod::verify aplod::viewer aplod::benchmarks GLEW::GLEW OpenGL::OpenGL glfw PkgConfig::IMGUI nlohmann_json::nlohmann_json glm::glm TBB::tbb)
target_compile_definitions(aplod_cli PRIVATE APLOD_VERSION="${PROJECT_VERSION}" APLOD_DATA_DIR="${PROJECT_SOURCE_DIR}/data" APLOD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
aplod_apply_options(aplod_cli)

add_executable(aplod main.cpp)
target_link_libraries(aplod PRIVATE aplod_cli TBB::tbb)
aplod_apply_options(aplod)
