include(GoogleTest)
find_package(fcl REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)

add_executable(hurdle_geometry_tests
  geometry/ssv_test.cpp
  geometry/distance_test.cpp
  geometry/distance_brute_force_test.cpp
  geometry/fcl_peer_test.cpp
  geometry/collision_environment_test.cpp
  geometry/bounding_box_test.cpp
  geometry/tessellation_test.cpp
  geometry/allocation_test.cpp
)
target_include_directories(hurdle_geometry_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(hurdle_geometry_tests PRIVATE hurdle::geometry GTest::gtest_main GTest::gmock fcl)
gtest_discover_tests(hurdle_geometry_tests DISCOVERY_TIMEOUT 60)

add_executable(hurdle_datasets_tests
  datasets/scene_test.cpp
  datasets/embree_scene_test.cpp
  datasets/io_test.cpp
  datasets/sensor_model_test.cpp
)
target_include_directories(hurdle_datasets_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(hurdle_datasets_tests PRIVATE HURDLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(hurdle_datasets_tests PRIVATE hurdle::datasets GTest::gtest_main GTest::gmock
  opencv_core opencv_imgcodecs)
gtest_discover_tests(hurdle_datasets_tests DISCOVERY_TIMEOUT 60)

add_executable(hurdle_perception_tests
  perception/ssv_fit_test.cpp
  perception/obstacle_detector_test.cpp
  perception/tracker_test.cpp
  perception/accuracy_test.cpp
)
target_include_directories(hurdle_perception_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(hurdle_perception_tests PRIVATE HURDLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(hurdle_perception_tests PRIVATE hurdle::perception GTest::gtest_main GTest::gmock)
gtest_discover_tests(hurdle_perception_tests DISCOVERY_TIMEOUT 60)
