#pragma once
// Textures the generated scenes carry, drawn by the project's own code: a
// tiled floor (sRGB base colour), fluting for a plinth (a tangent-space normal
// map) and a pierced lattice screen (base colour with a cut-out alpha). They
// give the generated scenes every texture path of the renderer (sRGB decode,
// normal mapping with tangents, alpha-tested passes and shadows) without any
// third-party image data.
#include "io/formats/image_io.h"

namespace vpl {

// 4 x 4 square tiles of two tones (warm cream and terracotta, each tile's tone
// varied by a few percent) parted by 2-pixel grout lines; sRGB, opaque.
ImageRgba8 floorTilesTexture(int size = 128);

// Six vertical flutes across u (cosine grooves): the tangent-space normal
// normalize(-0.4 sin(2 pi 6 u), 0, 1), encoded as n * 0.5 + 0.5; opaque.
ImageRgba8 flutedNormalTexture(int size = 64);

// A diagonal lattice of dark wood bars (alpha 255) around square holes
// (alpha 0): with alphaMode MASK light passes through the holes and the
// bars cast a patterned shadow.
ImageRgba8 latticeTexture(int size = 64);

}  // namespace vpl
