#include "cli/commands.h"

#include "gpu/context.h"
#include "io/formats/config_yaml.h"
#include "io/formats/gltf_loader.h"
#include "io/formats/scene_gen.h"
#include "io/formats/scene_source.h"
#include "io/sys/atomic_file.h"
#include "pipeline/text.h"

#include <cstdio>
#include <filesystem>
#include <string_view>
#include <utility>

namespace vpl::cli {

int printVersion() {
    std::printf("vplpool %s (%s build%s)\n", VPLPOOL_VERSION, VPLPOOL_BUILD_TYPE,
                VPLPOOL_HAVE_REFERENCE ? "" : ", without reference, compare and sweep");
    for (const auto& line : gpu::probeBackends()) std::printf("  %s\n", line.c_str());
    return 0;
}

int runInspect(const std::string& scenePath, const std::vector<std::string>& allowFolders) {
    const Scene scene = loadScene(scenePath, UriPolicy{allowedFoldersFromCommandLine(allowFolders)});
    // Names come from the file: shown, escapes and all, never obeyed by the terminal.
    std::fputs(printableText(describeScene(scene)).c_str(), stdout);
    return 0;
}

int runGenerate(const std::string& name, const std::string& outPath) {
    const auto glb = generateSceneGlb(name);
    const auto parent = std::filesystem::path(outPath).parent_path();
    if (!parent.empty()) ensureWritableFolder(parent.string());
    writeFileAtomic(outPath, glb);
    std::printf("wrote %s (%zu bytes)\n", outPath.c_str(), glb.size());
    return 0;
}

}  // namespace vpl::cli
