# File formats: YAML configs, glTF/Draco scenes in and GLB out, PNG/EXR images,
# .vdb volumes, OpenColorIO displays, the URI policy, the generated scenes.
file(GLOB FORMATS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/gltf/*.cpp)
# image_any.cpp reads any image through OpenImageIO; it is its own target so
# that vplpool_formats (and everything the GPU bench links) never loads OIIO.
list(FILTER FORMATS_SOURCES EXCLUDE REGEX "/image_any\\.cpp$")
# The .vdb reader links OpenVDB where the build has it; otherwise its stand-in
# refuses .vdb volumes and names the packages (see the top CMakeLists.txt).
list(FILTER FORMATS_SOURCES EXCLUDE REGEX "/vdb_(loader|loader_missing|file_check)\\.cpp$")
if(VPLPOOL_HAVE_OPENVDB)
  add_library(vplpool_vdb STATIC vdb_loader.cpp vdb_file_check.cpp)
  target_link_libraries(vplpool_vdb PUBLIC vplpool_pipeline PRIVATE OpenVDB::openvdb)
else()
  add_library(vplpool_vdb STATIC vdb_loader_missing.cpp)
  target_link_libraries(vplpool_vdb PUBLIC vplpool_pipeline)
endif()
# OpenColorIO display transforms (--ocio) link OpenColorIO where the build has
# it, into the vplpool binary alone; otherwise the stand-in refuses --ocio.
list(FILTER FORMATS_SOURCES EXCLUDE REGEX "/ocio_display(_missing)?\\.cpp$")
if(OCIO_FOUND)
  add_library(vplpool_ocio STATIC ocio_display.cpp)
  target_link_libraries(vplpool_ocio PUBLIC vplpool_pipeline PRIVATE vplpool_sys PkgConfig::OCIO)
else()
  add_library(vplpool_ocio STATIC ocio_display_missing.cpp)
  target_link_libraries(vplpool_ocio PUBLIC vplpool_pipeline)
endif()
add_library(vplpool_formats STATIC ${FORMATS_SOURCES})
target_link_libraries(vplpool_formats
  PUBLIC vplpool_sys vplpool_pipeline
  PRIVATE draco::draco yaml-cpp nlohmann_json::nlohmann_json ZLIB::ZLIB vplpool_vdb)
# stb's headers only: stb_image (PNG and JPEG decoders only) and tinygltf are
# compiled in io/formats/third_party.cpp, stb_image_write in io/formats/image_io.cpp.
# Debian's libstb (every stb_image decoder: GIF, BMP, PSD, HDR, ...) is not
# linked, and neither is its prebuilt libtinygltf; Draco primitives are decoded
# in io/formats/gltf/draco.cpp with draco::draco directly rather than through
# tinygltf's unchecked Draco path. The glTF loader's other files are under gltf/.
target_include_directories(vplpool_formats SYSTEM PRIVATE ${STB_INCLUDE_DIRS})
if(VPLPOOL_HAVE_MESHOPT)
  target_link_libraries(vplpool_formats PRIVATE meshoptimizer::meshoptimizer)
  target_compile_definitions(vplpool_formats PRIVATE VPLPOOL_HAVE_MESHOPT=1)
endif()

if(VPLPOOL_HAVE_REFERENCE)
  add_library(vplpool_oiio STATIC image_any.cpp)
  target_link_libraries(vplpool_oiio PUBLIC vplpool_pipeline PRIVATE vplpool_sys PkgConfig::OIIO)
endif()
