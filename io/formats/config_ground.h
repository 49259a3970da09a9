#pragma once
// The config's `ground:` (docs/config.md, "Ground"; pipeline/ground.h): `true`
// (a visible ground at the bounds' bottom), `shadow_catcher`, or a map of
// `height`, `radius`, `color` and `shadow_catcher`. Errors are InputErrors at
// the value's line and column.
#include "io/formats/yaml_reader.h"
#include "pipeline/config.h"

namespace vpl {

GroundSpec parseGround(const yaml::Reader& reader, const yaml::Val& v);

}  // namespace vpl
