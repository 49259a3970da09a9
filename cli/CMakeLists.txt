# The vplpool binary: flags -> options -> the run, farm and renderer libraries -> exit code.
add_executable(vplpool main.cpp commands.cpp render_command.cpp golden_check.cpp
                       plan_command.cpp effect_probe.cpp farm_command.cpp)
target_link_libraries(vplpool PRIVATE vplpool_farm vplpool_run vplpool_gpu vplpool_record vplpool_formats
                                      vplpool_ocio vplpool_sys vplpool_pipeline CLI11::CLI11 nlohmann_json::nlohmann_json)
# reference, compare and sweep need Embree, TBB and OpenImageIO (see the top
# CMakeLists.txt); without them those commands say what to install.
if(VPLPOOL_HAVE_REFERENCE)
  # The colour-chart measurement, a library of its own: tests/reference asserts its aim in process.
  add_library(vplpool_chart STATIC colour_chart_run.cpp)
  target_link_libraries(vplpool_chart PUBLIC vplpool_reference vplpool_gpu vplpool_record vplpool_formats vplpool_pipeline)
  target_sources(vplpool PRIVATE reference_command.cpp compare_command.cpp sweep_command.cpp chart_command.cpp)
  target_link_libraries(vplpool PRIVATE vplpool_chart vplpool_reference vplpool_oiio)
else()
  target_sources(vplpool PRIVATE without_reference.cpp)
endif()
target_compile_definitions(vplpool PRIVATE
  VPLPOOL_VERSION="${PROJECT_VERSION}" VPLPOOL_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
  VPLPOOL_HAVE_REFERENCE=$<BOOL:${VPLPOOL_HAVE_REFERENCE}>)
set_target_properties(vplpool PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
