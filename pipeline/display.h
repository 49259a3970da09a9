#pragma once
// From scene-linear radiance to the 8-bit image a viewer sees, exactly as
// gpu/shaders/resolve.frag.glsl does it (exposure 2^EV, tone map, sRGB
// encode, round to 8 bits), so CPU renders (the reference) and GPU renders
// give the same PNG for the same radiance. Also the sRGB decode used for
// colour textures.
#include "pipeline/config.h"

#include <cstdint>
#include <vector>

namespace vpl {

// The tone map of resolve.frag.glsl applied to exposed radiance x (>= 0):
// ACES is Narkowicz's 2015 fit, Reinhard x / (1 + x), Clamp min(x, 1),
// PbrNeutral Khronos PBR Neutral (a base colour c under white light, c + 0.04
// with its Fresnel, displays as c up to 0.76, hue kept as it compresses). The
// result is clamped to [0, 1]. x is bounded first as the shader bounds it
// (64 for ACES, 1e30 otherwise), so huge radiance displays as white, not black.
glm::vec3 toneMap(const glm::vec3& x, ToneMap op);

// IEC 61966-2-1 sRGB transfer functions on [0, 1] (inputs are clamped).
float srgbEncode(float linear);
float srgbDecode(float encoded);

// Premultiplied radiance (3 floats a pixel) over `alpha` (one a pixel, clamped
// to [0, 1], non-finite as 0) -> the covering colour itself, radiance / alpha
// (0 where alpha is 0). Pixels past alpha's end are copied as they are.
std::vector<float> straightRgb(const std::vector<float>& premultiplied, const std::vector<float>& alpha);
// Sets each RGBA8 pixel's alpha byte to round(alpha * 255) (alpha clamped as above).
void putAlpha(std::vector<std::uint8_t>& rgba8, const std::vector<float>& alpha);

// Linear RGB (3 floats per pixel) -> RGBA8 (alpha 255): non-finite values
// become 0 (as the shader's finiteOrZero), then radiance * 2^exposureEv is
// tone mapped, sRGB encoded and rounded to the nearest 8-bit level. With
// `alpha` (one per pixel: a transparent background's coverage, the radiance
// premultiplied by it), the colour shown is straightRgb's and the alpha byte
// putAlpha's: straight alpha, as PNG has it (resolve.frag.glsl does the same).
std::vector<std::uint8_t> displayRgba8(const std::vector<float>& linearRgb, float exposureEv, ToneMap op,
                                       const std::vector<float>& alpha = {});

}  // namespace vpl
