#pragma once
// YAML render configs. Unknown keys, wrong types, non-finite numbers and
// out-of-range values are InputErrors carrying file:line:column.
#include "pipeline/config.h"

#include <string>

namespace vpl {

// Reads and parses a config file. Relative paths in it (scene, output folder)
// are resolved against the config file's folder.
Config loadConfigFile(const std::string& path);

// Parses config text; `name` is the file name used in messages and `baseDir`
// the folder relative paths are resolved against.
Config parseConfigText(const std::string& text, const std::string& name, const std::string& baseDir);

}  // namespace vpl
