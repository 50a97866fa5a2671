find_package(embree 3 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)
find_package(PCL 1.13 REQUIRED COMPONENTS common io)
find_package(nlohmann_json 3 REQUIRED)

hurdle_add_module(datasets
  frame.cpp
  scene.cpp
  embree_scene.cpp
  io.cpp
  sensor_model.cpp
  synth.cpp
  ground_truth.cpp
)
# PCL's include paths as system headers, privately: they stay out of our public headers.
target_include_directories(hurdle_datasets SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(hurdle_datasets
  PUBLIC hurdle::geometry
  PRIVATE embree opencv_core opencv_imgcodecs ${PCL_IO_LIBRARIES} ${PCL_COMMON_LIBRARIES}
          nlohmann_json::nlohmann_json)
