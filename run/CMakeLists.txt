# A run, below the commands that start one and GL-free: the config a command
# line asks for (a config, a scene or the embedded default, then the options on
# top), the output folders' rules and locks, Ctrl-C and SIGTERM, a batch of
# configs and its exit code, what a GPU render reads, loaded and checked, and
# a run's session (its folder, resume point, frame loop, record, report and
# video: run_session.h, which render and reference run through) with run.json's
# record. The
# config fuzzer and the unit tests link it without GL.
file(GLOB CONFIG_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/configs/*.yaml)
set(CONFIGS_CPP ${CMAKE_CURRENT_BINARY_DIR}/embedded_configs.cpp)
# The configs shipped in configs/ are embedded, so `vplpool render` works from any folder.
add_custom_command(
  OUTPUT ${CONFIGS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${CONFIGS_CPP} -DDIR=${CMAKE_SOURCE_DIR}/configs
          -DGLOB=*.yaml -DSYMBOL=kEmbeddedConfigs -P ${CMAKE_SOURCE_DIR}/cmake/EmbedFiles.cmake
  DEPENDS ${CONFIG_FILES} ${CMAKE_SOURCE_DIR}/cmake/EmbedFiles.cmake
  COMMENT "Embedding configs" VERBATIM)
file(GLOB RUN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vplpool_run STATIC ${RUN_SOURCES} ${CONFIGS_CPP})
target_link_libraries(vplpool_run
  PUBLIC vplpool_record vplpool_formats vplpool_ocio vplpool_sys vplpool_pipeline nlohmann_json::nlohmann_json)
