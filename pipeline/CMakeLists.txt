find_package(PkgConfig REQUIRED)
# PLplot's CMake package references bindings Debian ships separately; its pkg-config file is
# complete.
pkg_check_modules(PLPLOTCXX REQUIRED IMPORTED_TARGET plplot-c++)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

hurdle_add_module(pipeline
  obstacle_models.cpp
  figures.cpp
  evaluation.cpp
  ground_truth.cpp
  closed_loop.cpp
)
target_link_libraries(hurdle_pipeline
  PUBLIC hurdle::geometry hurdle::datasets hurdle::walking hurdle::perception
  PRIVATE PkgConfig::PLPLOTCXX TBB::tbb nlohmann_json::nlohmann_json)
