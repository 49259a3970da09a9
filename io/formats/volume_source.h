#pragma once
// The config's volumes as pipeline Volumes: a generated box directly, a .vdb
// fog grid through io/formats/vdb_loader. Each result passes Volume::validate().
#include "pipeline/config.h"
#include "pipeline/volume.h"

#include <vector>

namespace vpl {

// Throws InputError (from the loader) for a bad .vdb volume.
std::vector<Volume> loadVolumes(const std::vector<VolumeSpec>& specs);

}  // namespace vpl
