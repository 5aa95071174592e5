# Benchmarks: ./run bench runs every holonav-bench-* here (docs/benchmarks.md).
add_executable(holonav-bench-calibration calibration_bench.cc)
target_link_libraries(holonav-bench-calibration PRIVATE holonav_calibration holonav_sim
  holonav_behavior opencv_calib3d opencv_core holonav_warnings)
target_compile_definitions(holonav-bench-calibration PRIVATE HOLONAV_BINARY_DIR="${CMAKE_BINARY_DIR}")
