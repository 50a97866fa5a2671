hurdle_add_module(geometry
  ssv.cpp
  distance.cpp
  collision_environment.cpp
  bounding_box.cpp
  tessellation.cpp
)
target_link_libraries(hurdle_geometry PUBLIC Eigen3::Eigen)
