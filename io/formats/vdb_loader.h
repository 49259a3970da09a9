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
// and the reason, in this reader's words (never OpenVDB's exception text,
// which can quote the file's bytes):
// - at `file:`: a file that is not there or has no VDB magic number; one this
//   reader cannot read: a format version outside 222..224, a truncated file
//   (any grid's recorded end past the file's end, any read past it, bytes
//   after the last grid, a grid that does not end where its descriptor says),
//   a damaged one (a length or count that OpenVDB 10 would trust and that does
//   not fit: io/formats/vdb_file_check.h walks every part before OpenVDB reads it), a
//   file without grid offsets (io::Stream's) holding a grid that is not float;
// - at `grid:`: a missing grid (the message lists the grids present); a grid
//   that is not float; a level set (a surface, not a medium: convert it to fog
//   first, e.g. OpenVDB's tools::sdfToFogVolume; this reader does not
//   convert); an empty grid; a non-zero background (a medium filling all
//   space); a non-linear or non-finite or singular transform; non-finite
//   values; a dense copy above kMaxVolumeVoxels voxels (its size counted in
//   64 bits); active voxels beyond +-2^30 in index, where OpenVDB's dense copy
//   overflows its 32-bit indices.
// OpenVDB prints nothing meanwhile: std::cout and std::cerr discard while it
// reads (its log4cplus console writes warnings to stdout).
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
