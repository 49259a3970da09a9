// PNG and JPEG decoding to RGBA8: the checks made before stb_image allocates, then the decode.
#include "io/formats/image_decode.h"

#include "io/formats/stb_image_calls.h"

#include <climits>
#include <cstring>

namespace vpl {

std::string decodeImageRgba8(const std::uint8_t* bytes, std::size_t size, const ImageHeader& header,
                             ImageRgba8& out) {
    if (size > std::size_t(INT_MAX)) return "more than the 2 GiB stb_image reads";
    const int n = int(size);
    int w = 0, h = 0, comp = 0;
    if (!stb_image::info(bytes, n, &w, &h, &comp))
        return std::string(stb_image::failureReason() ? stb_image::failureReason() : "unknown format") +
               " (PNG or JPEG expected)";
    // The caller's limits were checked against the header's size: stb_image must read the same.
    if (w <= 0 || h <= 0 || std::uint32_t(w) != header.width || std::uint32_t(h) != header.height)
        return "stb_image reads " + std::to_string(w) + "x" + std::to_string(h) + " where the " + header.kind +
               " header declares " + std::to_string(header.width) + "x" + std::to_string(header.height);
    // stb_image allocates for the declared size before it decodes, and fills
    // what a truncated file lacks: a header claiming 16384^2 pixels over a few
    // bytes would cost a gigabyte. So a file too small to hold the image it
    // declares is refused first. PNG: deflate shrinks at most 1032:1, and no PNG
    // stores less than 1 bit per pixel plus a filter byte per row. JPEG (the
    // Huffman-coded kinds stb_image reads): every 8x8 block of the full-resolution
    // component codes its DC coefficient in at least one bit.
    static const std::uint8_t pngMagic[4] = {0x89, 'P', 'N', 'G'};
    static const std::uint8_t jpegMagic[3] = {0xFF, 0xD8, 0xFF};
    const std::uint64_t W = std::uint64_t(w), H = std::uint64_t(h), bits = std::uint64_t(size) * 8;
    const char* kind = nullptr;
    if (size >= 4 && std::memcmp(bytes, pngMagic, 4) == 0 && bits * 1032 < H * (1 + (W + 7) / 8) * 8) kind = "PNG";
    if (size >= 3 && std::memcmp(bytes, jpegMagic, 3) == 0 && bits < ((W + 7) / 8) * ((H + 7) / 8)) kind = "JPEG";
    if (kind)
        return std::string("the ") + kind + " declares " + std::to_string(w) + "x" + std::to_string(h) +
               " pixels, more than its " + std::to_string(size) + " bytes can hold (corrupt or truncated)";
    // Asking for 4 channels expands grey/grey-alpha/RGB; 16-bit data comes back as 8-bit.
    std::uint8_t* px = stb_image::loadRgba8(bytes, n, &w, &h, &comp);
    if (!px) return stb_image::failureReason() ? stb_image::failureReason() : "decode failed";
    out.width = w;
    out.height = h;
    out.rgba.assign(px, px + std::size_t(w) * std::size_t(h) * 4);
    stb_image::freeImage(px);
    return "";
}

}  // namespace vpl
