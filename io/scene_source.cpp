#include "io/scene_source.h"

#include "io/gltf_loader.h"
#include "io/scene_gen.h"

namespace vpl {

Scene loadScene(const std::string& pathOrGenerated) {
    static const std::string kPrefix = "generated:";
    if (pathOrGenerated.rfind(kPrefix, 0) == 0)
        return loadGlbFromMemory(generateSceneGlb(pathOrGenerated.substr(kPrefix.size())), pathOrGenerated);
    return loadGltfFile(pathOrGenerated);
}

}  // namespace vpl
