#pragma once
// One entry point for "where does the scene come from": a glTF file, or
// "generated:NAME" for the project's own scenes (made in memory as Draco GLB
// and read back through the same loader).
#include "pipeline/config.h"
#include "pipeline/scene.h"

#include <string>

namespace vpl {

Scene loadScene(const std::string& pathOrGenerated);

// The config's scene. A file that is not there, a folder or anything else that
// is not a regular file is reported at the place that named it (the config's
// `scene:` line, or --scene); errors inside the scene name the scene file.
Scene loadScene(const Config& config);

}  // namespace vpl
