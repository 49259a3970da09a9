#pragma once
// One entry point for "where does the scene come from": a glTF file, or
// "generated:NAME" for the project's own scenes (made in memory as Draco GLB
// and read back through the same loader).
#include "io/formats/uri_policy.h"
#include "pipeline/config.h"
#include "pipeline/scene.h"

#include <string>

namespace vpl {

// `policy`: what a file's URIs may reach (io/formats/uri_policy.h).
Scene loadScene(const std::string& pathOrGenerated, const UriPolicy& policy = {});

// The config's scene. A file that is not there, a folder or anything else that
// is not a regular file is reported at the place that named it (the config's
// `scene:` line, or --scene); errors inside the scene name the scene file. Its
// URIs may reach config.sceneAllowFolders too. The config's volumes are
// loaded into Scene::volumes (io/formats/volume_source.h); a bad one is an InputError.
Scene loadScene(const Config& config);

}  // namespace vpl
