# File formats: glTF/Draco scenes in and out, YAML configs, PNG/EXR images,
# statistics files. Depends on pipeline/ only.
file(GLOB IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vplpool_io STATIC ${IO_SOURCES})
target_link_libraries(vplpool_io
  PUBLIC vplpool_pipeline
  PRIVATE draco::draco yaml-cpp nlohmann_json::nlohmann_json PkgConfig::STB)
# tinygltf's implementation is compiled in io/gltf_loader.cpp (Debian's
# prebuilt libtinygltf is not linked); Draco primitives are decoded there with
# draco::draco directly rather than through tinygltf's unchecked Draco path.
