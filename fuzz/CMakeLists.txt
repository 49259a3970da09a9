# libFuzzer targets, built when configured with clang and -DVPLPOOL_FUZZ=ON
# (fuzz/run.sh does both). cmake/Sanitizers.cmake already gives every target
# coverage instrumentation and ASan/UBSan; these add libFuzzer's main.
foreach(name gltf_fuzzer config_fuzzer)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE vplpool_io vplpool_pipeline)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
# The config fuzzer applies command-line overrides as `vplpool render` does.
target_link_libraries(config_fuzzer PRIVATE vplpool_cli_config)

# Writes the seed corpora: the project's generated scenes, a plain (non-Draco)
# GLB, and given .glb/.gltf files with external buffers and images embedded.
add_executable(fuzz_seeds fuzz_seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE vplpool_io vplpool_pipeline nlohmann_json::nlohmann_json)
