# File formats: glTF/Draco scenes in and out, YAML configs, PNG/EXR images,
# statistics files. Depends on pipeline/ only.
file(GLOB IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vplpool_io STATIC ${IO_SOURCES})
target_link_libraries(vplpool_io
  PUBLIC vplpool_pipeline
  PRIVATE draco::draco yaml-cpp nlohmann_json::nlohmann_json PkgConfig::STB)
# tinygltf's implementation is compiled here with Draco enabled (Debian's
# prebuilt libtinygltf lacks Draco); the Debian .so is deliberately not linked.
target_compile_definitions(vplpool_io PRIVATE TINYGLTF_ENABLE_DRACO)
