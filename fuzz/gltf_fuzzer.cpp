// libFuzzer target: any bytes through the glTF loader, as .gltf JSON or as GLB
// (the GLB magic decides), and through describeScene when they load. Bad input
// must come back as an InputError; anything else (a crash, another exception,
// a sanitizer report, a leak, an allocation past libFuzzer's limit) is a finding.
#include "io/formats/gltf_loader.h"
#include "pipeline/error.h"

#include <cstddef>
#include <cstdint>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::vector<std::uint8_t> bytes(data, data + size);
    try {
        // No folder in the name: external URIs resolve against the working
        // directory, which fuzz/run.sh keeps empty.
        const vpl::Scene scene = vpl::loadGltfFromMemory(bytes, "fuzz-input.gltf");
        (void)vpl::describeScene(scene);
    } catch (const vpl::InputError&) {
        // The expected outcome for most inputs.
    }
    return 0;
}
