find_package(embree 3 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)
find_package(PCL 1.13 REQUIRED COMPONENTS common io)
find_package(nlohmann_json 3 REQUIRED)

# The frame type alone (datasets/frame.hpp, Eigen only): what a module that takes depth frames
# without reading or rendering them links (perception), instead of Embree, PCL's IO, OpenCV's
# codecs and nlohmann-json with the rest of datasets.
add_library(hurdle_frame frame.cpp)
add_library(hurdle::frame ALIAS hurdle_frame)
target_include_directories(hurdle_frame PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(hurdle_frame PUBLIC cxx_std_20)
target_link_libraries(hurdle_frame PUBLIC Eigen3::Eigen)

hurdle_add_module(datasets
  scene.cpp
  embree_scene.cpp
  io_tum.cpp
  io_image.cpp
  io_pcd.cpp
  io_reader.cpp
  sensor_model.cpp
  synth.cpp
  ground_truth.cpp
)
# PCL's include paths as system headers, privately: they stay out of our public headers.
target_include_directories(hurdle_datasets SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(hurdle_datasets
  PUBLIC hurdle::geometry hurdle::frame
  PRIVATE embree opencv_core opencv_imgcodecs ${PCL_IO_LIBRARIES} ${PCL_COMMON_LIBRARIES}
          nlohmann_json::nlohmann_json)
