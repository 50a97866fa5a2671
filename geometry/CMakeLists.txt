hurdle_add_module(geometry
  ssv.cpp
  distance.cpp
  distance_batch.cpp
  collision_environment.cpp
  bounding_box.cpp
  tessellation.cpp
  convex_distance.cpp
)
target_link_libraries(hurdle_geometry PUBLIC Eigen3::Eigen)
# The batch kernels must round like the scalar ones (no fused multiply-adds in the AVX2/AVX-512
# builds); sqrt without errno and selects over non-trapping arithmetic let them vectorise.
# Neither option changes a result.
set_source_files_properties(distance_batch.cpp PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno;-fno-trapping-math")
