#include "io/formats/file_sniff.h"

#include <cstring>

namespace vpl {

namespace {

std::uint32_t be32(const std::uint8_t* p) {
    return std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | std::uint32_t(p[3]);
}
std::uint32_t be16(const std::uint8_t* p) { return std::uint32_t(p[0]) << 8 | std::uint32_t(p[1]); }

std::optional<ImageHeader> pngHeader(const std::uint8_t* b, std::size_t size) {
    static const std::uint8_t signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    // Signature, then the IHDR chunk: length, "IHDR", width, height, bit depth, colour type.
    if (size < 26 || std::memcmp(b, signature, 8) != 0 || std::memcmp(b + 12, "IHDR", 4) != 0) return std::nullopt;
    ImageHeader h;
    h.kind = "PNG";
    h.width = be32(b + 16);
    h.height = be32(b + 20);
    h.bitsPerChannel = b[24] == 16 ? 16 : 8;
    switch (b[25]) {
        case 0: h.channels = 1; break;  // grey
        case 2: h.channels = 3; break;  // RGB
        case 3: h.channels = 3; break;  // palette, expanded to RGB
        case 4: h.channels = 2; break;  // grey + alpha
        case 6: h.channels = 4; break;  // RGBA
        default: return std::nullopt;
    }
    return h;
}

std::optional<ImageHeader> jpegHeader(const std::uint8_t* b, std::size_t size) {
    if (size < 4 || b[0] != 0xFF || b[1] != 0xD8) return std::nullopt;
    std::size_t pos = 2;
    // Marker segments up to the first frame header (SOF0..SOF15 but DHT C4, JPG C8, DAC CC).
    while (pos + 4 <= size) {
        if (b[pos] != 0xFF) return std::nullopt;
        const std::uint8_t marker = b[pos + 1];
        if (marker == 0xFF) {  // fill byte
            ++pos;
            continue;
        }
        if (marker == 0xD8 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {  // no length
            pos += 2;
            continue;
        }
        const std::size_t length = be16(b + pos + 2);
        if (length < 2) return std::nullopt;
        if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
            if (pos + 10 > size || length < 8) return std::nullopt;
            ImageHeader h;
            h.kind = "JPEG";
            h.bitsPerChannel = b[pos + 4];
            h.height = be16(b + pos + 5);
            h.width = be16(b + pos + 7);
            h.channels = b[pos + 9];
            return h;
        }
        if (marker == 0xD9 || marker == 0xDA) return std::nullopt;  // end, or scan data before a frame header
        pos += 2 + length;
    }
    return std::nullopt;
}

}  // namespace

bool looksLikeJsonObject(const std::vector<std::uint8_t>& bytes) {
    std::size_t i = 0;
    if (bytes.size() >= 3 && bytes[0] == 0xEF && bytes[1] == 0xBB && bytes[2] == 0xBF) i = 3;
    while (i < bytes.size() && (bytes[i] == ' ' || bytes[i] == '\t' || bytes[i] == '\n' || bytes[i] == '\r')) ++i;
    return i < bytes.size() && bytes[i] == '{';
}

std::optional<ImageHeader> readImageHeader(const std::uint8_t* bytes, std::size_t size) {
    if (auto h = pngHeader(bytes, size)) return h;
    return jpegHeader(bytes, size);
}

}  // namespace vpl
