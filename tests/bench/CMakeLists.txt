# Benchmarks: ./run bench runs every holonav-bench-* here (docs/benchmarks.md).
add_executable(holonav-bench-calibration calibration_bench.cc)
target_link_libraries(holonav-bench-calibration PRIVATE holonav_calibration holonav_sim
  holonav_behavior holonav_test_support opencv_calib3d opencv_core holonav_warnings)
target_compile_definitions(holonav-bench-calibration PRIVATE HOLONAV_BINARY_DIR="${CMAKE_BINARY_DIR}")

add_executable(holonav-bench-localization localization_bench.cc)
target_link_libraries(holonav-bench-localization PRIVATE holonav_localization holonav_calibration holonav_sim holonav_test_support
  holonav_behavior opencv_imgproc opencv_imgcodecs opencv_core holonav_warnings)

add_executable(holonav-bench-cycle cycle_bench.cc)
target_link_libraries(holonav-bench-cycle PRIVATE holonav_localization holonav_io benchmark::benchmark
  holonav_warnings)

add_executable(holonav-bench-nav nav_bench.cc)
target_link_libraries(holonav-bench-nav PRIVATE holonav_planning holonav_dwa holonav_warnings)
target_compile_definitions(holonav-bench-nav PRIVATE HOLONAV_SHARED_DATA="${HOLONAV_SHARED_DATA}")

add_executable(holonav-bench-alignment alignment_bench.cc)
target_link_libraries(holonav-bench-alignment PRIVATE holonav_alignment holonav_sim holonav_warnings)
target_compile_definitions(holonav-bench-alignment PRIVATE HOLONAV_SHARED_DATA="${HOLONAV_SHARED_DATA}")

add_executable(holonav-bench-reanchoring reanchoring_bench.cc)
target_link_libraries(holonav-bench-reanchoring PRIVATE holonav_test_support holonav_warnings)
target_compile_definitions(holonav-bench-reanchoring PRIVATE HOLONAV_SHARED_DATA="${HOLONAV_SHARED_DATA}")

add_executable(holonav-bench-bridge bridge_bench.cc)
target_link_libraries(holonav-bench-bridge PRIVATE holonav_bridge_server holonav_localization holonav_warnings)

# The simulated companion app measured as companion_bench.sh measures the C# core.
add_executable(holonav-bench-companion companion_bench.cc)
target_link_libraries(holonav-bench-companion PRIVATE holonav_companion_sim holonav_warnings)

if(HOLONAV_WITH_NAOQI)
  # Motion commands over a qi session on loopback (remote mode) vs in process.
  add_executable(holonav-bench-naoqi naoqi_bench.cc)
  target_link_libraries(holonav-bench-naoqi PRIVATE holonav_fake_naoqi holonav_naoqi holonav_sim
    holonav_warnings)
  set_target_properties(holonav-bench-naoqi PROPERTIES CXX_EXTENSIONS ON)
  target_compile_definitions(holonav-bench-naoqi PRIVATE HOLONAV_SHARED_DATA="${HOLONAV_SHARED_DATA}")
endif()

add_executable(holonav-bench-obstacles obstacles_bench.cc)
target_link_libraries(holonav-bench-obstacles PRIVATE holonav_planning holonav_service holonav_sim
  holonav_warnings)
