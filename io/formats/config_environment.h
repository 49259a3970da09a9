#pragma once
// The config's `environment:` (docs/config.md, "Environment"): an image file,
// generated:sky, or a map with `file` or `color`, `intensity` and
// `rotation_deg`. Errors are InputErrors at the value's line and column.
#include "io/formats/yaml_reader.h"
#include "pipeline/config.h"

#include <functional>
#include <string>

namespace vpl {

// `v` is the `environment:` value; `resolvePath` makes a file relative to the
// config's folder (generated:NAME as it is).
EnvironmentSpec parseEnvironment(const yaml::Reader& reader, const yaml::Val& v,
                                 const std::function<std::string(const std::string&)>& resolvePath);

}  // namespace vpl
