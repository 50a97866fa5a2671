find_package(urdfdom REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

hurdle_add_module(walking
  robot_model.cpp
  kinematics.cpp
  collision_model.cpp
  rmrc.cpp
  collision_cost.cpp
  rca.cpp
  ssta.cpp
  preview_control.cpp
  step_planner.cpp
  support_polygon.cpp
  swing_trajectory.cpp
  walking_pattern.cpp
  walk.cpp
  online_walk.cpp
)
target_link_libraries(hurdle_walking
  PUBLIC hurdle::geometry Eigen3::Eigen
  PRIVATE urdfdom::urdfdom_model nlohmann_json::nlohmann_json)
# The model files live in the source tree; tools and tests find them through default_model_dir().
target_compile_definitions(hurdle_walking PRIVATE
  HURDLE_WALKING_MODEL_DIR="${CMAKE_CURRENT_SOURCE_DIR}/models")
