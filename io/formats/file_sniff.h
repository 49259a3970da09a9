#pragma once
// What a file's first bytes say it is, read without decoding it: lets the
// loaders refuse a file of the wrong kind, or an image too large to decode,
// before they allocate for it, and say so without quoting its bytes.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace vpl {

// True when the bytes open a JSON object: '{' after optional whitespace and a UTF-8 byte order mark.
bool looksLikeJsonObject(const std::vector<std::uint8_t>& bytes);

// The size a PNG (IHDR) or JPEG (SOFn) header declares.
struct ImageHeader {
    const char* kind = "";   // "PNG" or "JPEG"
    std::uint32_t width = 0, height = 0;
    int channels = 0;        // as stored: 1 grey .. 4 RGBA (a palette PNG counts 3)
    int bitsPerChannel = 8;  // 8 or 16 (PNG), 8 or 12 (JPEG)
};
// nullopt: neither signature, or no complete header in `size` bytes.
std::optional<ImageHeader> readImageHeader(const std::uint8_t* bytes, std::size_t size);

}  // namespace vpl
