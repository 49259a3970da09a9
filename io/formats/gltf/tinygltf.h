#pragma once
// tinygltf's header with the options its implementation (io/formats/third_party.cpp) is compiled with.
// Every file that includes tinygltf includes it through here, so that they all see the same
// declarations: tinygltf's stb_image_write path is left out, and stb_image is not included by
// tinygltf (io/formats/third_party.cpp includes the restricted copy itself, before the implementation).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wtype-limits"
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_INCLUDE_STB_IMAGE
#include <tiny_gltf.h>
#pragma GCC diagnostic pop
