find_package(benchmark REQUIRED)
find_package(fcl REQUIRED)

add_executable(hurdle_bench_geometry bench_geometry.cpp)
target_link_libraries(hurdle_bench_geometry PRIVATE hurdle::geometry benchmark::benchmark fcl)

add_executable(hurdle_bench_datasets bench_datasets.cpp)
target_link_libraries(hurdle_bench_datasets PRIVATE hurdle::datasets benchmark::benchmark)

find_package(PCL 1.13 REQUIRED COMPONENTS common filters search kdtree sample_consensus segmentation)
add_executable(hurdle_bench_perception bench_perception.cpp)
target_include_directories(hurdle_bench_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(hurdle_bench_perception PRIVATE HURDLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(hurdle_bench_perception PRIVATE hurdle::perception hurdle::datasets benchmark::benchmark ${PCL_LIBRARIES})

add_executable(hurdle_bench_walking bench_walking.cpp bench_walking_cycle.cpp)
target_link_libraries(hurdle_bench_walking PRIVATE hurdle::walking benchmark::benchmark)

add_executable(hurdle_bench_ground_truth bench_ground_truth.cpp)
target_link_libraries(hurdle_bench_ground_truth PRIVATE hurdle::pipeline benchmark::benchmark)

add_executable(hurdle_bench_pipeline bench_pipeline.cpp)
target_link_libraries(hurdle_bench_pipeline PRIVATE hurdle::pipeline benchmark::benchmark)
