#include "io/formats/scene_textures.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace vpl {
namespace {

ImageRgba8 blank(int size) {
    ImageRgba8 image;
    image.width = image.height = size;
    image.rgba.assign(std::size_t(size) * std::size_t(size) * 4, 255);
    return image;
}

void put(ImageRgba8& image, int x, int y, float r, float g, float b, float a = 255.f) {
    std::uint8_t* p = &image.rgba[(std::size_t(y) * std::size_t(image.width) + std::size_t(x)) * 4];
    const auto byte = [](float v) { return std::uint8_t(std::clamp(std::lround(v), 0L, 255L)); };
    p[0] = byte(r);
    p[1] = byte(g);
    p[2] = byte(b);
    p[3] = byte(a);
}

// A fixed value in [0, 1) per tile: the same texture on every run and machine.
float tileJitter(int i, int j) {
    std::uint32_t h = std::uint32_t(i) * 73856093u ^ std::uint32_t(j) * 19349663u;
    h ^= h >> 13;
    h *= 0x5bd1e995u;
    h ^= h >> 15;
    return float(h & 0xffffu) / 65536.f;
}

}  // namespace

ImageRgba8 floorTilesTexture(int size) {
    ImageRgba8 image = blank(size);
    const int tiles = 4, tile = size / tiles, grout = 2;
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const int i = x / tile, j = y / tile;
            if (x % tile < grout || y % tile < grout) {
                put(image, x, y, 118, 112, 104);
                continue;
            }
            const bool cream = (i + j) % 2 == 0;
            const float shade = 0.94f + 0.12f * tileJitter(i, j);
            if (cream) put(image, x, y, 214 * shade, 200 * shade, 170 * shade);
            else put(image, x, y, 176 * shade, 104 * shade, 70 * shade);
        }
    return image;
}

ImageRgba8 flutedNormalTexture(int size) {
    ImageRgba8 image = blank(size);
    const float flutes = 6.f, tilt = 0.4f, twoPi = 6.28318530718f;  // tilt: the steepest slope, about 22 degrees
    for (int x = 0; x < size; ++x) {
        const float u = (float(x) + 0.5f) / float(size);
        const float slope = tilt * std::sin(twoPi * flutes * u);  // dh/du of cosine grooves, scaled
        const float len = std::sqrt(slope * slope + 1.f);
        const float nx = -slope / len, nz = 1.f / len;
        for (int y = 0; y < size; ++y) put(image, x, y, (nx * 0.5f + 0.5f) * 255.f, 127.5f, (nz * 0.5f + 0.5f) * 255.f);
    }
    return image;
}

ImageRgba8 latticeTexture(int size) {
    ImageRgba8 image = blank(size);
    const float period = float(size) / 4.f, bar = 0.18f;  // bar half-width as a fraction of the period
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const float a = std::fmod((float(x) + float(y) + 1.f) / period, 1.f);
            const float b = std::fmod((float(x) - float(y) + float(size) + 0.f) / period, 1.f);
            const bool onBar = std::min(a, 1.f - a) < bar || std::min(b, 1.f - b) < bar;
            const bool frame = x < 3 || y < 3 || x >= size - 3 || y >= size - 3;
            put(image, x, y, 112, 72, 44, onBar || frame ? 255.f : 0.f);
        }
    return image;
}

}  // namespace vpl
