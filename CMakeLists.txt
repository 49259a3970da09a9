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
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
# The CPU reference renderer (reference/) and image reading for `compare` (io/image_any).
find_package(TBB CONFIG REQUIRED)
find_package(embree 3 CONFIG REQUIRED)
find_package(OpenImageIO CONFIG REQUIRED)
# OIIO's exported target names /usr/include/opencv4, which Debian does not ship.
foreach(prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
  get_target_property(dirs OpenImageIO::OpenImageIO ${prop})
  if(dirs)
    list(FILTER dirs EXCLUDE REGEX "opencv4")
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${prop} "${dirs}")
  endif()
endforeach()

add_compile_options(-Wall -Wextra -Wno-missing-field-initializers)

add_subdirectory(pipeline)
add_subdirectory(io)
add_subdirectory(gpu)
add_subdirectory(reference)
add_subdirectory(cli)
add_subdirectory(bench)

include(CTest)
if(BUILD_TESTING)
  find_package(GTest CONFIG REQUIRED)
  add_subdirectory(tests)
endif()
