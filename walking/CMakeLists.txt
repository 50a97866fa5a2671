hurdle_add_module(walking
  preview_control.cpp
  step_planner.cpp
  support_polygon.cpp
  swing_trajectory.cpp
  walking_pattern.cpp
)
target_link_libraries(hurdle_walking PUBLIC Eigen3::Eigen hurdle::geometry)
