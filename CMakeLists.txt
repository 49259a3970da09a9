cmake_minimum_required(VERSION 3.25)
project(vplpool VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Where the third-party test scenes live (read-only, never copied into the repo).
set(VPLPOOL_SCENES "${CMAKE_SOURCE_DIR}/../shared/scenes" CACHE PATH "Third-party test scenes")

find_package(glm CONFIG REQUIRED)
find_package(draco CONFIG REQUIRED)
find_package(yaml-cpp CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
# stb (libstb-dev) for its headers only: its library, with every stb_image decoder, is not linked (io/CMakeLists.txt).
pkg_check_modules(STB REQUIRED stb)
# zlib deflates the PNGs stb_image_write frames (io/formats/image_io.cpp says why).
find_package(ZLIB REQUIRED)
# The CPU reference (reference/: Embree, TBB) and reading any image format
# (io/formats/image_any: OpenImageIO) serve `reference`, `compare`, `sweep` and the
# tests, not rendering: a build without them renders, and those commands say
# what to install. VPLPOOL_FULL=ON (what `./vplpool test` configures) makes
# them required. OpenImageIO is found through pkg-config: its CMake package
# refuses to configure unless the openimageio-tools binaries exist, which
# nothing here runs.
option(VPLPOOL_FULL "Require the reference renderer, compare and sweep (Embree, TBB, OpenImageIO) and OpenVDB" OFF)
if(VPLPOOL_FULL)
  set(vplpool_optional REQUIRED)
else()
  set(vplpool_optional QUIET)
endif()
find_package(TBB CONFIG ${vplpool_optional})
find_package(embree 3 CONFIG ${vplpool_optional})
pkg_check_modules(OIIO ${vplpool_optional} IMPORTED_TARGET OpenImageIO)
# OpenVDB reads .vdb volumes (io/formats/vdb_loader.cpp); without it the build
# renders, and a config with a .vdb volume says what to install. It has only a
# find module, which needs TBB found first, stops the configure (REQUIRED
# inside it) where zlib (found above) or Boost.Iostreams is missing, and sets
# BUILD_SHARED_LIBS ON in this scope: look for those first, and keep the
# project's own setting.
find_package(Boost ${vplpool_optional} COMPONENTS iostreams)
if(TBB_FOUND AND TARGET ZLIB::ZLIB AND TARGET Boost::iostreams)
  set(vplpool_shared_libs "${BUILD_SHARED_LIBS}")
  list(APPEND CMAKE_MODULE_PATH /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB)
  find_package(OpenVDB ${vplpool_optional})
  set(BUILD_SHARED_LIBS "${vplpool_shared_libs}")
endif()
# OpenColorIO serves --ocio display transforms alone; without it --ocio is refused.
# Through pkg-config: Debian installs its CMake package where find_package does not look.
pkg_check_modules(OCIO ${vplpool_optional} IMPORTED_TARGET OpenColorIO)
if(NOT OCIO_FOUND)
  message(STATUS "vplpool: OpenColorIO not found: --ocio is refused (Debian: libopencolorio-dev)")
endif()
# meshoptimizer decodes EXT_meshopt_compression (io/formats/gltf/meshopt.cpp); without
# it a file that requires the extension is refused, naming the package.
find_package(meshoptimizer CONFIG QUIET)
if(TARGET meshoptimizer::meshoptimizer)
  set(VPLPOOL_HAVE_MESHOPT ON)
else()
  set(VPLPOOL_HAVE_MESHOPT OFF)
  message(STATUS "vplpool: meshoptimizer not found: glTF files requiring EXT_meshopt_compression are refused (Debian: libmeshoptimizer-dev)")
endif()
if(TARGET OpenVDB::openvdb)
  set(VPLPOOL_HAVE_OPENVDB ON)
else()
  set(VPLPOOL_HAVE_OPENVDB OFF)
  message(STATUS "vplpool: OpenVDB not found: .vdb volumes are refused (Debian: libopenvdb-dev libboost-iostreams-dev zlib1g-dev)")
endif()
if(TBB_FOUND AND embree_FOUND AND OIIO_FOUND)
  set(VPLPOOL_HAVE_REFERENCE ON)
else()
  set(VPLPOOL_HAVE_REFERENCE OFF)
  message(STATUS "vplpool: Embree, TBB or OpenImageIO not found: building without `reference`, `compare`, "
                 "`sweep` and the tests (Debian: libembree-dev libtbb-dev libopenimageio-dev)")
endif()

add_compile_options(-Wall -Wextra -Wno-missing-field-initializers)
include(cmake/Sanitizers.cmake)

add_subdirectory(pipeline)
add_subdirectory(io)
add_subdirectory(gpu)
if(VPLPOOL_HAVE_REFERENCE)
  add_subdirectory(reference)
endif()
add_subdirectory(run)
add_subdirectory(farm)
add_subdirectory(cli)
add_subdirectory(bench)
if(VPLPOOL_FUZZ)
  add_subdirectory(fuzz)
endif()

include(CTest)
# The suite checks every mode against the reference, so it needs the full build.
if(BUILD_TESTING AND NOT VPLPOOL_HAVE_REFERENCE)
  message(STATUS "vplpool: tests not built (they need the reference renderer: configure with -DVPLPOOL_FULL=ON)")
elseif(BUILD_TESTING)
  find_package(GTest CONFIG REQUIRED)
  add_subdirectory(tests)
endif()
