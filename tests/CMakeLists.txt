include(GoogleTest)
find_package(fcl REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)

# hurdle_<module>_tests from the listed sources, linked to hurdle::<module>, GoogleTest and LIBS;
# the tests find ../shared/fixtures through HURDLE_SOURCE_DIR.
function(hurdle_add_tests module)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  set(target hurdle_${module}_tests)
  add_executable(${target} ${ARG_SOURCES})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${target} PRIVATE HURDLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${target} PRIVATE hurdle::${module} GTest::gtest_main GTest::gmock ${ARG_LIBS})
  # GoogleTest, Eigen and the standard headers every test file includes, parsed once per target
  # (about a quarter of a test file's compile time).
  if(HURDLE_PRECOMPILED_HEADERS)
    target_precompile_headers(${target} PRIVATE
      <gtest/gtest.h> <gmock/gmock.h> <Eigen/Core> <Eigen/Geometry>
      <cmath> <filesystem> <fstream> <random> <string> <vector>)
  endif()
  # Named <module>.<Suite>.<Test>, so that `ctest -R <module>` selects a module's tests.
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 TEST_PREFIX "${module}.")
endfunction()

hurdle_add_tests(geometry
  SOURCES
    geometry/ssv_test.cpp
    geometry/distance_test.cpp
    geometry/distance_brute_force_test.cpp
    geometry/distance_batch_test.cpp
    geometry/fcl_peer_test.cpp
    geometry/collision_environment_test.cpp
    geometry/bounding_box_test.cpp
    geometry/tessellation_test.cpp
    geometry/allocation_test.cpp
    geometry/convex_distance_test.cpp
  LIBS fcl)

hurdle_add_tests(datasets
  SOURCES
    datasets/scene_test.cpp
    datasets/embree_scene_test.cpp
    datasets/io_test.cpp
    datasets/sensor_model_test.cpp
    datasets/ground_truth_test.cpp
  LIBS opencv_core opencv_imgcodecs)

hurdle_add_tests(perception
  SOURCES
    perception/ssv_fit_test.cpp
    perception/obstacle_detector_test.cpp
    perception/tracker_test.cpp
    perception/report_test.cpp
    perception/accuracy_test.cpp
    perception/tight_fit_test.cpp
    perception/adversarial_test.cpp
  LIBS hurdle::datasets opencv_core opencv_imgcodecs nlohmann_json::nlohmann_json)

hurdle_add_tests(walking
  SOURCES
    walking/robot_model_test.cpp
    walking/kinematics_test.cpp
    walking/rmrc_test.cpp
    walking/walk_test.cpp
    walking/preview_control_test.cpp
    walking/step_planner_test.cpp
    walking/support_polygon_test.cpp
    walking/swing_trajectory_test.cpp
    walking/walking_pattern_test.cpp
    walking/avoidance_test.cpp
    walking/online_walk_test.cpp
  LIBS nlohmann_json::nlohmann_json)

hurdle_add_tests(pipeline
  SOURCES
    pipeline/pipeline_test.cpp
    pipeline/evaluation_test.cpp
    pipeline/ground_truth_test.cpp
    pipeline/report_html_test.cpp
    pipeline/closed_loop_test.cpp
  LIBS opencv_core opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json)
add_subdirectory(fuzz)

# The hurdle tool as a user runs it: exit codes and messages.
foreach(case walk bad-input synth-eval)
  add_test(NAME tools.Cli.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/cli_test.sh $<TARGET_FILE:hurdle> ${case})
endforeach()
