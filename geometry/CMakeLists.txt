add_library(hurdle_geometry
  ssv.cpp
  distance.cpp
  collision_environment.cpp
  bounding_box.cpp
  tessellation.cpp
)
add_library(hurdle::geometry ALIAS hurdle_geometry)
target_include_directories(hurdle_geometry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hurdle_geometry PUBLIC Eigen3::Eigen)
target_compile_features(hurdle_geometry PUBLIC cxx_std_20)
