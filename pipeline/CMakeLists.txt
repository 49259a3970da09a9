# The scene model, keyframes, frame resolution and (later) the VPL pool's rules.
# Links nothing but GLM: no GL, EGL, OSMesa, tinygltf, YAML or image library.
file(GLOB PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vplpool_pipeline STATIC ${PIPELINE_SOURCES})
target_include_directories(vplpool_pipeline PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(vplpool_pipeline PUBLIC glm::glm)
target_compile_definitions(vplpool_pipeline PUBLIC GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL)
