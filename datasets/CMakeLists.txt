find_package(embree 3 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)
find_package(PCL 1.13 REQUIRED COMPONENTS common io)
find_package(nlohmann_json 3 REQUIRED)

add_library(hurdle_datasets
  frame.cpp
  scene.cpp
  embree_scene.cpp
  io.cpp
  sensor_model.cpp
  synth.cpp
)
add_library(hurdle::datasets ALIAS hurdle_datasets)
target_include_directories(hurdle_datasets PUBLIC ${PROJECT_SOURCE_DIR})
# PCL's include paths as system headers, privately: they stay out of our public headers.
target_include_directories(hurdle_datasets SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(hurdle_datasets
  PUBLIC hurdle::geometry
  PRIVATE embree opencv_core opencv_imgcodecs ${PCL_IO_LIBRARIES} ${PCL_COMMON_LIBRARIES}
          nlohmann_json::nlohmann_json)
