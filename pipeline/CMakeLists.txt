hurdle_add_module(pipeline
  obstacle_models.cpp
)
target_link_libraries(hurdle_pipeline
  PUBLIC hurdle::geometry hurdle::datasets hurdle::walking
  PRIVATE hurdle::perception)
