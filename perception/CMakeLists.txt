find_package(CGAL 5 REQUIRED)

add_library(hurdle_perception
  ssv_fit.cpp
)
add_library(hurdle::perception ALIAS hurdle_perception)
target_include_directories(hurdle_perception PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hurdle_perception PUBLIC hurdle::geometry hurdle::datasets PRIVATE CGAL::CGAL)
