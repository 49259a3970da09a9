#pragma once
// Frame images: 8-bit sRGB PNG and linear float OpenEXR (uncompressed
// scanlines, R, G, B and, with alpha, A as 32-bit float), both written
// atomically. A PNG's alpha is straight (its colour is the surface's), an
// EXR's premultiplied (its R, G, B already scaled by A), as each format expects.
#include <cstdint>
#include <string>
#include <vector>

namespace vpl {

struct ImageRgbF {
    int width = 0, height = 0;
    std::vector<float> rgb;  // top row first
    std::vector<float> alpha;  // one per pixel, or empty: no A channel (opaque)
};

struct ImageRgba8 {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgba;  // top row first
};

void writePng(const std::string& path, const ImageRgba8& image);
void writeExr(const std::string& path, const ImageRgbF& image);

// Encodes without writing (tests, hashing).
std::vector<std::uint8_t> encodePng(const ImageRgba8& image);
std::vector<std::uint8_t> encodeExr(const ImageRgbF& image);

// Readers. readExr understands the files writeExr writes (uncompressed
// scanline, FLOAT or HALF channels named R, G, B, optional A: `alpha` then
// holds it) and throws
// InputError for anything else; readPng takes any PNG stb_image decodes of
// at most 2^28 pixels (16384x16384), and refuses a larger one, a file that is
// not a PNG whatever its name (GIF, BMP, JPEG, ...), and one too short for the
// pixels its header declares, before decoding (io/formats/image_decode.h).
ImageRgbF readExr(const std::string& path);
ImageRgba8 readPng(const std::string& path);

}  // namespace vpl
