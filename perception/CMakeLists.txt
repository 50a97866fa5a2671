find_package(CGAL 5 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(PCL 1.13 REQUIRED COMPONENTS common sample_consensus segmentation)
find_package(nlohmann_json 3 REQUIRED)

hurdle_add_module(perception
  ssv_fit.cpp
  obstacle_detector.cpp
  report.cpp
  tracker.cpp
  obstacle_fit.cpp
  tum_baseline.cpp
)
# PCL's include paths as system headers, privately: they stay out of our public headers.
target_include_directories(hurdle_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(hurdle_perception
  PUBLIC hurdle::geometry hurdle::frame
  PRIVATE CGAL::CGAL opencv_core opencv_imgproc opencv_imgcodecs ${PCL_COMMON_LIBRARIES} ${PCL_SAMPLE_CONSENSUS_LIBRARIES}
          ${PCL_SEGMENTATION_LIBRARIES} nlohmann_json::nlohmann_json)
