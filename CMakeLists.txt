cmake_minimum_required(VERSION 3.22)
# C is enabled because PCL's VTK config needs MPI::MPI_C (see FACTS.md).
project(hurdle VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(HURDLE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(HURDLE_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
set(HURDLE_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")
option(HURDLE_PRECOMPILED_HEADERS "Precompile the tests' and the tool's common headers" ON)
option(HURDLE_FUZZ "Build the libFuzzer targets hurdle_fuzz_* (clang; with HURDLE_SANITIZE)" OFF)

add_compile_options(-Wall -Wextra)
if(HURDLE_SANITIZE)
  add_compile_options(-fsanitize=${HURDLE_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${HURDLE_SANITIZE})
  # HURDLE_SANITIZED: the tests shorten their studies under the sanitizers. Not clang's missing
  # __SANITIZE_ADDRESS__: defining it switches Eigen to its own aligned allocator, whose blocks
  # PCL's shared libraries (built without it) free with std::free.
  add_compile_definitions(HURDLE_SANITIZED=1)
endif()
if(HURDLE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HURDLE_FUZZ needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
                        "configure with -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  # Coverage instrumentation everywhere; only the fuzz binaries link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# One library target per module: hurdle_<name> with the alias hurdle::<name>, headers included
# from the repository root ("geometry/ssv.hpp").
function(hurdle_add_module name)
  add_library(hurdle_${name} ${ARGN})
  add_library(hurdle::${name} ALIAS hurdle_${name})
  target_include_directories(hurdle_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_features(hurdle_${name} PUBLIC cxx_std_20)
endfunction()

add_subdirectory(geometry)
add_subdirectory(datasets)
add_subdirectory(perception)
add_subdirectory(walking)
add_subdirectory(pipeline)
add_subdirectory(tools)

if(HURDLE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
