// The third-party single-header libraries' implementations: stb_image (PNG and JPEG only) and tinygltf.
// Alone in this file because they are most of the glTF loader's compile time, and so that the binary
// holds exactly one stb_image, the restricted one (io/formats/image_decode.h is its interface).
//
// stb_image is compiled static (internal linkage) so that no other translation unit or library can
// clash with it; the few functions at the end are the only way in. tinygltf's own Draco decoder is
// left out (TINYGLTF_ENABLE_DRACO is not defined): it ignores decode failures, follows unchecked
// indices and can dereference a null attribute, so Draco primitives are decoded in io/formats/gltf/draco.cpp.
#include "io/formats/stb_image_calls.h"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wtype-limits"
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
// glTF images are PNG or JPEG, and so are the PNGs readPng reads: stb_image's other decoders
// (GIF, BMP, PSD, HDR, PIC, ...) are left out so that bytes from a file can never reach them.
#define STBI_ONLY_PNG
#define STBI_ONLY_JPEG
#include <stb/stb_image.h>
#define TINYGLTF_IMPLEMENTATION
#include "io/formats/gltf/tinygltf.h"
#pragma GCC diagnostic pop

namespace vpl::stb_image {

bool info(const std::uint8_t* bytes, int size, int* width, int* height, int* channels) {
    return stbi_info_from_memory(bytes, size, width, height, channels) != 0;
}

std::uint8_t* loadRgba8(const std::uint8_t* bytes, int size, int* width, int* height, int* channels) {
    return stbi_load_from_memory(bytes, size, width, height, channels, 4);
}

void freeImage(std::uint8_t* pixels) { stbi_image_free(pixels); }

const char* failureReason() { return stbi_failure_reason(); }

}  // namespace vpl::stb_image
