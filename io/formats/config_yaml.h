#pragma once
// YAML render configs. Unknown keys, wrong types, non-finite numbers and
// out-of-range values are InputErrors carrying file:line:column.
#include "pipeline/config.h"

#include <cstddef>
#include <string>

namespace vpl {

// The largest config file read: YAML's node tree takes up to ~350 times the
// text's size in memory (a flow list of one-digit numbers: 371 MB peak for
// 1 MiB, 3.9 GB for 16 MiB), so this keeps a config's peak under ~400 MB.
inline constexpr std::size_t kMaxConfigBytes = 1024 * 1024;

// Reads and parses a config file. Relative paths in it (scene, output folder)
// are resolved against the config file's folder. Throws InputError naming the
// file when it is missing, a folder, not a regular file (a device, a pipe) or
// larger than kMaxConfigBytes, before reading more than that.
Config loadConfigFile(const std::string& path);

// Parses config text; `name` is the file name used in messages and `baseDir`
// the folder relative paths are resolved against.
Config parseConfigText(const std::string& text, const std::string& name, const std::string& baseDir);

}  // namespace vpl
