#pragma once
// OpenVDB fog grids in, the dense pipeline Volume out (pipeline/volume.h).
//
// What is read: the float grid named spec.grid in spec.file, of class fog
// volume (or unknown class), with a linear (affine) transform. Its values are
// copied, active and inactive alike (what OpenVDB's own samplers read, so
// active tiles count as the voxels they cover), over the active bounding box
// grown by one voxel on each side, so that trilinear lookup falls to the
// background (0) at the surface as OpenVDB's BoxSampler does. Negative values
// are clamped to 0 (filtered fog can dip below 0; a medium cannot).
// The grid's world is placed by spec.worldFromVolume.
//
// Refused, as InputError at the config's `file:` (or `grid:`) with the file
// and the reason: a file that is not there or not a VDB file; a missing grid
// (the message lists the grids present); a grid that is not float; a level
// set (a surface, not a medium: convert it to fog first, e.g. OpenVDB's
// tools::sdfToFogVolume; this reader does not convert); an empty grid; a
// non-zero background (a medium filling all space); a non-linear or
// non-finite or singular transform; non-finite values; a dense copy above
// kMaxVolumeVoxels voxels.
//
// A build without OpenVDB (it is optional for `render`) has this function
// too: it refuses every .vdb volume, naming the packages to install.
#include "pipeline/config.h"
#include "pipeline/volume.h"

#include <cstddef>

namespace vpl {

// 2^26 voxels: 256 MiB of floats on the CPU and as a GL_R32F 3D texture
// (e.g. 406^3, or 512 x 512 x 256).
inline constexpr std::size_t kMaxVolumeVoxels = std::size_t(1) << 26;

Volume loadVdbVolume(const VolumeSpec& spec);

// True when this build reads .vdb files.
bool haveOpenVdb();

}  // namespace vpl
