find_package(benchmark REQUIRED)
find_package(fcl REQUIRED)

add_executable(hurdle_bench_geometry bench_geometry.cpp)
target_link_libraries(hurdle_bench_geometry PRIVATE hurdle::geometry benchmark::benchmark fcl)

add_executable(hurdle_bench_datasets bench_datasets.cpp)
target_link_libraries(hurdle_bench_datasets PRIVATE hurdle::datasets benchmark::benchmark)
