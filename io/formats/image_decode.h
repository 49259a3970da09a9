#pragma once
// PNG and JPEG bytes to RGBA8 through the binary's one stb_image, with the checks every caller needs.
// (io/formats/third_party.cpp compiles it with only its PNG and JPEG decoders.)
#include "io/formats/file_sniff.h"
#include "io/formats/image_io.h"

#include <cstddef>
#include <cstdint>
#include <string>

namespace vpl {

// Decodes the PNG or JPEG `bytes` whose header the caller has read with readImageHeader
// (io/formats/file_sniff.h) and accepted (its kind, its size against the caller's limit: stb_image
// allocates for the declared size before it decodes). Grey, grey-alpha and RGB are expanded to
// RGBA, 16-bit data comes back as 8-bit. Returns "" with `out` filled, or why the bytes were
// refused, with `out` untouched: a header stb_image cannot read; a size stb_image reads
// differently from `header`; fewer bytes than the declared pixels need (corrupt or truncated:
// stb_image would allocate the full size and pad what is missing); a failed decode.
std::string decodeImageRgba8(const std::uint8_t* bytes, std::size_t size, const ImageHeader& header,
                             ImageRgba8& out);

}  // namespace vpl
