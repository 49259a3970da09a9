# File formats: glTF/Draco scenes in and out, YAML configs, PNG/EXR images,
# statistics files. Depends on pipeline/ only.
file(GLOB IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# image_any.cpp reads any image through OpenImageIO; it is its own target so
# that vplpool_io (and everything the GPU bench links) never loads OIIO.
list(FILTER IO_SOURCES EXCLUDE REGEX "/image_any\\.cpp$")
add_library(vplpool_io STATIC ${IO_SOURCES})
target_link_libraries(vplpool_io
  PUBLIC vplpool_pipeline
  PRIVATE draco::draco yaml-cpp nlohmann_json::nlohmann_json PkgConfig::STB)
# tinygltf's implementation is compiled in io/gltf_loader.cpp (Debian's
# prebuilt libtinygltf is not linked); Draco primitives are decoded there with
# draco::draco directly rather than through tinygltf's unchecked Draco path.

if(VPLPOOL_HAVE_REFERENCE)
  add_library(vplpool_io_oiio STATIC image_any.cpp)
  target_link_libraries(vplpool_io_oiio PUBLIC vplpool_pipeline PRIVATE PkgConfig::OIIO)
endif()
