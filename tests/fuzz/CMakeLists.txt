# Fuzz targets (one per reader, and the detector): tests/fuzz/README.md.
set(HURDLE_FUZZ_TARGETS scene mesh tum depth_image pcd robot detector)
set(HURDLE_FUZZ_LIBS hurdle::datasets hurdle::perception hurdle::walking)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)

# The normal suite replays the seed corpora and the regression inputs through the same targets.
set(sources)
foreach(t ${HURDLE_FUZZ_TARGETS})
  list(APPEND sources ${t}_fuzz.cpp)
endforeach()
add_executable(hurdle_fuzz_replay_tests fuzz_replay_test.cpp ${sources})
target_include_directories(hurdle_fuzz_replay_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(hurdle_fuzz_replay_tests PRIVATE HURDLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(hurdle_fuzz_replay_tests PRIVATE ${HURDLE_FUZZ_LIBS} GTest::gtest_main)
gtest_discover_tests(hurdle_fuzz_replay_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "fuzz.")

# Writes the seed corpora (committed under corpus/).
add_executable(hurdle_fuzz_make_corpus make_corpus.cpp)
target_include_directories(hurdle_fuzz_make_corpus PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(hurdle_fuzz_make_corpus PRIVATE hurdle::datasets hurdle::walking opencv_core opencv_imgcodecs)

# libFuzzer binaries hurdle_fuzz_<target>: -DHURDLE_FUZZ=ON with clang.
if(HURDLE_FUZZ)
  foreach(t ${HURDLE_FUZZ_TARGETS})
    add_executable(hurdle_fuzz_${t} ${t}_fuzz.cpp)
    target_include_directories(hurdle_fuzz_${t} PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_definitions(hurdle_fuzz_${t} PRIVATE HURDLE_FUZZ_MAIN)
    target_link_libraries(hurdle_fuzz_${t} PRIVATE ${HURDLE_FUZZ_LIBS})
    target_link_options(hurdle_fuzz_${t} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
