# vplpool-bench: frame-time ratios of the VPL modes, side by side in one run.
# It links no OpenImageIO or Embree, so it can be built and carried to a
# machine that has only GL drivers (see docs/benchmarks.md).
add_executable(vplpool_bench bench_main.cpp)
target_link_libraries(vplpool_bench PRIVATE vplpool_gpu vplpool_formats vplpool_sys vplpool_pipeline CLI11::CLI11)
target_compile_definitions(vplpool_bench PRIVATE
  VPLPOOL_VERSION="${PROJECT_VERSION}" VPLPOOL_BENCH_SCENES="${VPLPOOL_SCENES}"
  VPLPOOL_BENCH_DEFAULT_CONFIG="${CMAKE_SOURCE_DIR}/configs/default.yaml")
set_target_properties(vplpool_bench PROPERTIES OUTPUT_NAME vplpool-bench RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
