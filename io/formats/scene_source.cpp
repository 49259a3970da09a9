#include "io/formats/scene_source.h"

#include "io/formats/environment_source.h"

#include "io/formats/gltf_loader.h"
#include "io/formats/scene_gen.h"
#include "io/formats/volume_source.h"
#include "pipeline/error.h"
#include "pipeline/ground.h"

#include <algorithm>
#include <cstring>
#include <filesystem>

namespace vpl {
namespace {

bool isGenerated(const std::string& path) { return path.rfind(kGeneratedPrefix, 0) == 0; }

}  // namespace

Scene loadScene(const std::string& pathOrGenerated, const UriPolicy& policy) {
    if (isGenerated(pathOrGenerated))
        return loadGlbFromMemory(generateSceneGlb(pathOrGenerated.substr(std::strlen(kGeneratedPrefix))), pathOrGenerated);
    return loadGltfFile(pathOrGenerated, policy);
}

Scene loadScene(const Config& config) {
    const std::string& path = config.scenePath;
    std::error_code ec;
    if (!isGenerated(path) && !config.sceneWhere.file.empty()) {
        const auto status = std::filesystem::status(path, ec);
        if (!std::filesystem::exists(status)) throw InputError(config.sceneWhere, "scene file not found: " + path);
        if (std::filesystem::is_directory(status))
            throw InputError(config.sceneWhere, "scene " + path + " is a folder, not a glTF file (.gltf/.glb)");
        if (!std::filesystem::is_regular_file(status))
            throw InputError(config.sceneWhere, "scene " + path + " is not a regular file; a scene must be a .gltf/.glb file");
    }
    Scene scene = loadScene(path, UriPolicy{config.sceneAllowFolders});
    chooseAnimation(scene, config.animation);
    scene.volumes = loadVolumes(config.volumes);
    scene.environment = loadEnvironment(config.environment);
    if (config.ground.present) addGround(scene, config.ground);
    // The .vdb files are inputs like the scene's buffers: run.json's fingerprint and
    // the output-folder checks cover them.
    for (const VolumeSpec& v : config.volumes) {
        if (v.kind != VolumeSpec::Kind::Vdb) continue;
        const std::string canonical = std::filesystem::weakly_canonical(v.file, ec).string();
        const std::string& f = ec ? v.file : canonical;
        if (std::find(scene.sourceFiles.begin(), scene.sourceFiles.end(), f) == scene.sourceFiles.end())
            scene.sourceFiles.push_back(f);
    }
    if (config.environment.present && !config.environment.file.empty() && !isGenerated(config.environment.file)) {
        const std::string canonical = std::filesystem::weakly_canonical(config.environment.file, ec).string();
        scene.sourceFiles.push_back(ec ? config.environment.file : canonical);
    }
    return scene;
}

}  // namespace vpl
