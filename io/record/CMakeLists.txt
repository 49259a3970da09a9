# What a run leaves behind: the run folder (run.json, its identity rule, the
# program's own files), report.html and its SVG plots, the contact sheet,
# video.mp4, the sweep report.
file(GLOB RECORD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vplpool_record STATIC ${RECORD_SOURCES})
target_link_libraries(vplpool_record
  PUBLIC vplpool_formats vplpool_sys vplpool_pipeline
  PRIVATE nlohmann_json::nlohmann_json)
# report.html names the program that wrote it, as run.json does.
target_compile_definitions(vplpool_record PRIVATE
  VPLPOOL_VERSION="${PROJECT_VERSION}" VPLPOOL_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
