add_executable(vplpool ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp ${CMAKE_CURRENT_SOURCE_DIR}/commands.cpp)
target_link_libraries(vplpool PRIVATE vplpool_gpu vplpool_io vplpool_pipeline CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(vplpool PRIVATE
  VPLPOOL_VERSION="${PROJECT_VERSION}" VPLPOOL_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
set_target_properties(vplpool PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
