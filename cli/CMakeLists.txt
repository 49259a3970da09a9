# The configs shipped in configs/ are embedded, so `vplpool render` works from any folder.
file(GLOB CONFIG_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/configs/*.yaml)
set(CONFIGS_CPP ${CMAKE_CURRENT_BINARY_DIR}/embedded_configs.cpp)
add_custom_command(
  OUTPUT ${CONFIGS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${CONFIGS_CPP} -DDIR=${CMAKE_SOURCE_DIR}/configs
          -DGLOB=*.yaml -DSYMBOL=kEmbeddedConfigs -P ${CMAKE_SOURCE_DIR}/cmake/EmbedFiles.cmake
  DEPENDS ${CONFIG_FILES} ${CMAKE_SOURCE_DIR}/cmake/EmbedFiles.cmake
  COMMENT "Embedding configs" VERBATIM)

# The config a command line asks for (a config, a scene or the embedded default,
# then the options on top): no GL, so the config fuzzer and unit tests use it too.
add_library(vplpool_cli_config STATIC config_overrides.cpp farm_job.cpp ${CONFIGS_CPP})
target_link_libraries(vplpool_cli_config PUBLIC vplpool_io vplpool_pipeline nlohmann_json::nlohmann_json)

add_executable(vplpool main.cpp commands.cpp render_command.cpp batch.cpp config_json.cpp golden_check.cpp
                       plan_command.cpp effect_probe.cpp run_summary.cpp farm_command.cpp farm_merge.cpp)
target_link_libraries(vplpool PRIVATE vplpool_cli_config vplpool_gpu vplpool_io vplpool_io_ocio vplpool_pipeline CLI11::CLI11
                                      nlohmann_json::nlohmann_json)
# reference, compare and sweep need Embree, TBB and OpenImageIO (see the top
# CMakeLists.txt); without them those commands say what to install.
if(VPLPOOL_HAVE_REFERENCE)
  # The colour-chart measurement, a library of its own: tests/reference asserts its aim in process.
  add_library(vplpool_chart STATIC colour_chart_run.cpp)
  target_link_libraries(vplpool_chart PUBLIC vplpool_reference vplpool_gpu vplpool_io vplpool_pipeline)
  target_sources(vplpool PRIVATE reference_command.cpp compare_command.cpp sweep_command.cpp chart_command.cpp)
  target_link_libraries(vplpool PRIVATE vplpool_chart vplpool_reference vplpool_io_oiio)
else()
  target_sources(vplpool PRIVATE without_reference.cpp)
endif()
target_compile_definitions(vplpool PRIVATE
  VPLPOOL_VERSION="${PROJECT_VERSION}" VPLPOOL_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
  VPLPOOL_HAVE_REFERENCE=$<BOOL:${VPLPOOL_HAVE_REFERENCE}>)
set_target_properties(vplpool PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
