#pragma once
// One entry point for "where does the scene come from": a glTF file, or
// "generated:NAME" for the project's own scenes (made in memory as Draco GLB
// and read back through the same loader).
#include "pipeline/scene.h"

#include <string>

namespace vpl {

Scene loadScene(const std::string& pathOrGenerated);

}  // namespace vpl
