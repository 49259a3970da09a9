# Sanitizer and fuzzing builds. Both apply to every target, so this is
# included before any add_subdirectory.
#   -DCMAKE_BUILD_TYPE=Sanitize            -O1 -g, assertions on, ASan + UBSan: the
#                                          whole build and test suite under the
#                                          sanitizers (.ci/sanitize, build-asan)
#   -DVPLPOOL_SANITIZE=address,undefined   the same sanitizers on any build type
#   -DVPLPOOL_FUZZ=ON (clang only)         coverage for libFuzzer plus ASan/UBSan
#                                          everywhere, and the fuzz/ targets (fuzz/run.sh)
if(CMAKE_BUILD_TYPE STREQUAL "Sanitize")
  # A build type of our own: CMake gives it empty CMAKE_<LANG>_FLAGS_SANITIZE
  # (no NDEBUG, so assertions stay on), and the flags come from here.
  add_compile_options(-O1 -g)
  set(vplpool_default_sanitize "address,undefined")
else()
  set(vplpool_default_sanitize "")
endif()
set(VPLPOOL_SANITIZE "${vplpool_default_sanitize}" CACHE STRING
    "Comma-separated -fsanitize= list for every target, e.g. address,undefined")
option(VPLPOOL_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)

if(VPLPOOL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "VPLPOOL_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++ "
                        "-DCMAKE_C_COMPILER=clang")
  endif()
  if(NOT VPLPOOL_SANITIZE)
    set(VPLPOOL_SANITIZE "address,undefined")
  endif()
  # Coverage instrumentation only; the libFuzzer main is linked into the fuzz targets alone.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

if(VPLPOOL_SANITIZE)
  # A UBSan report aborts (exit code != 0) instead of printing and carrying on,
  # so a test or fuzzer cannot pass over undefined behaviour.
  add_compile_options(-fsanitize=${VPLPOOL_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${VPLPOOL_SANITIZE})
  message(STATUS "vplpool: sanitizers ${VPLPOOL_SANITIZE}")
endif()
