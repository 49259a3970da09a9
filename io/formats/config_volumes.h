#pragma once
// The config's `volumes:` list (docs/volumes.md): each entry a VDB fog grid
// (`file`, `grid`) or a generated constant box (`box: {min, max, density}`),
// a transform (translation / rotation / scale, or matrix), the medium's
// coefficients (scattering + absorption, or albedo + density_scale) and an
// optional anisotropy. Errors are InputErrors at the entry's line and column.
#include "io/formats/yaml_reader.h"
#include "pipeline/config.h"

#include <string>
#include <vector>

namespace vpl {

// `v` is the `volumes:` value; relative files resolve against baseDir.
std::vector<VolumeSpec> parseVolumes(const yaml::Reader& reader, const yaml::Val& v, const std::string& baseDir);

}  // namespace vpl
