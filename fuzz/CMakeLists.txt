# libFuzzer targets, built when configured with clang and -DVPLPOOL_FUZZ=ON
# (fuzz/run.sh does both). cmake/Sanitizers.cmake already gives every target
# coverage instrumentation and ASan/UBSan; these add libFuzzer's main.
foreach(name gltf_fuzzer config_fuzzer)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE vplpool_formats vplpool_pipeline)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
# The config fuzzer applies command-line overrides as `vplpool render` does.
target_link_libraries(config_fuzzer PRIVATE vplpool_run)
# The .vdb reader's fuzzer exists where the build reads .vdb files.
if(VPLPOOL_HAVE_OPENVDB)
  add_executable(vdb_fuzzer vdb_fuzzer.cpp)
  target_link_libraries(vdb_fuzzer PRIVATE vplpool_vdb vplpool_pipeline)
  target_link_options(vdb_fuzzer PRIVATE -fsanitize=fuzzer)
endif()

# Writes the seed corpora: the project's generated scenes, a plain (non-Draco)
# GLB, and given .glb/.gltf files with external buffers and images embedded;
# with --vdb, small .vdb files written with OpenVDB (where the build has it).
add_executable(fuzz_seeds fuzz_seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE vplpool_formats vplpool_pipeline nlohmann_json::nlohmann_json)
if(VPLPOOL_HAVE_OPENVDB)
  target_link_libraries(fuzz_seeds PRIVATE OpenVDB::openvdb)
endif()
target_compile_definitions(fuzz_seeds PRIVATE VPLPOOL_FUZZ_HAVE_OPENVDB=$<BOOL:${VPLPOOL_HAVE_OPENVDB}>)
