# Sanitizer and fuzzing builds. Both apply to every target, so this is
# included before any add_subdirectory.
#   -DVPLPOOL_SANITIZE=address,undefined   the whole build and test suite under
#                                          ASan/UBSan (.ci/sanitize, build-asan)
#   -DVPLPOOL_FUZZ=ON (clang only)         coverage for libFuzzer plus ASan/UBSan
#                                          everywhere, and the fuzz/ targets (fuzz/run.sh)
set(VPLPOOL_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list for every target, e.g. address,undefined")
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
