#pragma once
// Images of any format OpenImageIO reads (OpenEXR with any compression, as
// Blender writes them; PNG, TIFF, HDR, JPEG, ...), for comparing renders made
// elsewhere. Its own target (vplpool_oiio): nothing else links OIIO.
#include "io/formats/image_io.h"

#include <string>

namespace vpl {

struct ImageFileInfo {
    int width = 0, height = 0, channels = 0;
    bool floatingPoint = false;  // half, float or double samples (radiance); else integer (display-referred)
    std::string format;          // OIIO's format name, e.g. "openexr", "png"
};

// Reads the header only. Throws InputError naming the file when it is
// missing or not a readable image.
ImageFileInfo readImageInfo(const std::string& path);

// RGB as stored, as floats: radiance for float formats; integer formats as
// value / max (no colour-space conversion). Channels named R, G, B (or
// <layer>.R, .G, .B: the first layer that has all three) are used, else the
// first three; a one- or two-channel image is grey and repeats its first.
// An alpha channel (OIIO's, or one named A) fills `alpha`. OIIO associates a
// PNG's straight alpha on reading: its R, G, B come back multiplied by A.
// Throws InputError naming the file.
ImageRgbF readImageRgbF(const std::string& path);

// An environment image (io/formats/environment_source.h's reader): as
// readImageRgbF, refusing an image of more than maxTexels texels from its
// header, before its pixels are read.
ImageRgbF readEnvironmentImage(const std::string& path, long long maxTexels);

// The same channels as 8-bit RGBA (alpha 255, or the image's alpha channel),
// converted by OIIO (float values clamped to [0, 1] and scaled, no
// colour-space conversion).
ImageRgba8 readImageRgba8(const std::string& path);

}  // namespace vpl
