find_package(CLI11 REQUIRED)

add_executable(hurdle hurdle_main.cpp cli_util.cpp cmd_synth.cpp cmd_perceive.cpp cmd_walk.cpp cmd_eval.cpp cmd_run.cpp)
target_include_directories(hurdle PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(hurdle PRIVATE hurdle::datasets hurdle::perception hurdle::walking hurdle::pipeline CLI11::CLI11)
target_compile_definitions(hurdle PRIVATE HURDLE_VERSION="${PROJECT_VERSION}")
# CLI11 is header-only: a file that includes only it takes about 11 s at -O3; precompiled, each
# command's file compiles about 4 s faster.
if(HURDLE_PRECOMPILED_HEADERS)
  target_precompile_headers(hurdle PRIVATE <CLI/CLI.hpp> <Eigen/Core> <string> <vector>)
endif()

if(HURDLE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
