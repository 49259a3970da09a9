# Every tests/<area>/*_test.cpp is one GoogleTest executable. The folder gives
# the label: pipeline, run, farm, tree -> unit; io/* -> io; gpu -> gpu; hard -> hard;
# cli -> cli (the binary, driven); goldens -> golden (renders held against the
# committed goldens); reference -> reference (analytic and convergence checks of
# every mode against the path tracer). Tests find the
# shared scenes through $VPLPOOL_SCENES (default: the configured VPLPOOL_SCENES)
# and skip with a message where it is absent; the binary through $VPLPOOL_BIN.
# Each test gets its area's TIMEOUT in seconds: several times the slowest
# test's time in the sanitizer build (.ci/sanitize), where tests run 2-4x
# slower than in Release, so a hang fails the run instead of stalling CI.
include(GoogleTest)

function(vplpool_add_tests area label timeout)
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*_test.cpp)
  foreach(src ${tests})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main)
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${name} PRIVATE
      VPLPOOL_TEST_SCENES="${VPLPOOL_SCENES}" VPLPOOL_TEST_BIN="${CMAKE_BINARY_DIR}/vplpool"
      VPLPOOL_TEST_SOURCE="${CMAKE_SOURCE_DIR}" VPLPOOL_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp")
    gtest_discover_tests(${name} PROPERTIES LABELS ${label} TIMEOUT ${timeout} DISCOVERY_TIMEOUT 60)
    # The cli and golden tests run the binary: building them builds it, so they never test a stale one.
    if(label STREQUAL "cli" OR label STREQUAL "golden")
      add_dependencies(${name} vplpool)
    endif()
  endforeach()
endfunction()

vplpool_add_tests(pipeline unit 60 vplpool_pipeline)
# The rooms' arrows, read from the sources (docs/architecture.md).
vplpool_add_tests(tree unit 60)
vplpool_add_tests(io/sys io 120 vplpool_sys vplpool_pipeline)
vplpool_add_tests(io/formats io 120 vplpool_formats vplpool_sys vplpool_pipeline)
# The meshopt test encodes its files with meshoptimizer itself, where the build has it.
target_compile_definitions(gltf_meshopt_test PRIVATE VPLPOOL_TEST_HAVE_MESHOPT=$<BOOL:${VPLPOOL_HAVE_MESHOPT}>)
if(VPLPOOL_HAVE_MESHOPT)
  target_link_libraries(gltf_meshopt_test PRIVATE meshoptimizer::meshoptimizer)
endif()
vplpool_add_tests(io/record io 120 vplpool_record vplpool_formats vplpool_sys vplpool_pipeline)
# The .vdb reader's test writes its grids with OpenVDB itself (no python, no third-party file).
target_link_libraries(vdb_loader_test PRIVATE vplpool_vdb)
if(VPLPOOL_HAVE_OPENVDB)
  target_link_libraries(vdb_loader_test PRIVATE OpenVDB::openvdb)
endif()
target_compile_definitions(vdb_loader_test PRIVATE VPLPOOL_TEST_HAVE_OPENVDB=$<BOOL:${VPLPOOL_HAVE_OPENVDB}>)
vplpool_add_tests(run unit 60 vplpool_run vplpool_pipeline)
vplpool_add_tests(farm unit 60 vplpool_farm vplpool_pipeline)
# gpu tests reach GL directly (object names, state) through the same glad loader.
vplpool_add_tests(gpu gpu 300 vplpool_gpu vplpool_glad vplpool_formats vplpool_pipeline)
vplpool_add_tests(hard hard 300 vplpool_gpu vplpool_formats vplpool_pipeline)
# cli tests drive the binary; vplpool_formats writes the odd images they feed it (NaN EXRs);
# vplpool_run lets them apply command-line overrides in process.
vplpool_add_tests(cli cli 300 vplpool_run vplpool_record vplpool_formats vplpool_pipeline)
vplpool_add_tests(goldens golden 300 vplpool_pipeline)
vplpool_add_tests(reference reference 300 vplpool_reference vplpool_gpu vplpool_formats vplpool_pipeline)
target_link_libraries(colour_chart_render_test PRIVATE vplpool_chart)
# Reads the frames it writes back through OpenImageIO, as a compositor would.
target_link_libraries(transparent_background_test PRIVATE vplpool_oiio)
target_link_libraries(environment_light_test PRIVATE vplpool_oiio)
# The farm merge's kill test preloads this into vplpool: SIGKILL before the N-th file-system change.
add_library(kill_at_call SHARED cli/kill_at_call.cpp)
target_link_libraries(kill_at_call PRIVATE ${CMAKE_DL_LIBS})
add_dependencies(farm_safety_test kill_at_call)
target_compile_definitions(farm_safety_test PRIVATE VPLPOOL_TEST_KILL_LIB="$<TARGET_FILE:kill_at_call>")
# The farm commands on a real single-node Slurm cluster the script starts in a temp folder
# (tests/farm/slurm_cluster.sh): chunked renders must equal the sequential ones byte for
# byte. It skips (77) where it is not root or Slurm and munge are not installed.
add_test(NAME slurm_farm_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/farm/slurm_farm_test.sh $<TARGET_FILE:vplpool>)
set_tests_properties(slurm_farm_test PROPERTIES LABELS cli TIMEOUT 300 SKIP_RETURN_CODE 77)
